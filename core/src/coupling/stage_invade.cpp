// Stage 1 of a pressure step: invasion with trapping at the step's capillary pressure
// (seed §2.2, docs/physics.md § drainage). The pressure is held once, in the drainage state.
#include "run_context.hpp"

namespace drilos::core::run {

void invade_stage(Context& c, double pc, StepRecord& r) {
  const auto t0 = Clock::now();
  if (c.options.on_step) {
    c.phase_before = c.ds.phase;
    c.trapped_before = c.ds.trapped;
  }
  const InvasionReport inv = invade(c.net, c.ds, pc, c.s.drainage);
  if (c.options.on_step) c.phase_invaded = c.ds.phase;
  r.n_invaded = inv.n_invaded;
  r.breakthrough = inv.breakthrough;
  r.t_invasion += seconds_since(t0);
}

}  // namespace drilos::core::run
