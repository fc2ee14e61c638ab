// Opening a coupled drainage run (run_context.hpp): the validated inputs become a DEM model
// and state, the sample settles under gravity (new runs) or the checkpoint is restored
// (resumed runs), the first pore network is built and the initial observables are taken.
#include <cstdio>

#include "drilos/base/error.hpp"
#include "drilos/core/version.hpp"
#include "run_context.hpp"

namespace drilos::core::run {
namespace {

// Side walls of a laterally unconfined sample become membranes (run_context.hpp), after the
// settling (which keeps them fixed: the cube as cut and taped, before any suction).
void release_side_walls(Context& c) {
  if (c.s.rigid || c.s.lateral != LateralBoundary::kMembrane) return;
  for (int w = 0; w < 4; ++w) {
    Wall& wall = c.state.walls[static_cast<std::size_t>(w)];
    if (wall.mode == WallMode::kOff) continue;
    wall.mode = WallMode::kStress;
  }
}

// Interface layer and initial layer heights of a coated sample.
void init_layers(Context& c) {
  const auto& pos = c.positions();
  c.layers.interface = interface_layer(pos, c.packing.radius, c.packing.material, c.packing.box_lo.z());
  c.layers.present = !c.layers.interface.empty();
  if (!c.layers.present) return;
  const LayerHeights h = layer_heights(pos, c.packing.material, c.layers.interface, c.packing.box_lo.z(), c.h0);
  c.layers.h0 = {h.slab, h.interface, h.matrix};
}

}  // namespace

void open_run(Context& c) {
  const Packing& packing = c.packing;
  const SimulationSettings& s = c.s;
  validate(s);
  c.source = c.options.packing_source.empty() ? "packing" : c.options.packing_source;
  if (packing.size() == 0) fail(c.source, "particles", "an empty packing", "at least one sphere");
  if (packing.position.size() != packing.size())
    fail(c.source, "positions", std::to_string(packing.position.size()), std::to_string(packing.size()));
  if (!((packing.box_hi - packing.box_lo).minCoeff() > 0.0))
    fail(c.source, "box", "an empty box", "box_hi > box_lo on every axis");
  c.settings_text = settings_toml(s);
  c.files = !c.options.out_dir.empty();
  c.checkpoint_path = c.options.out_dir / "checkpoint.h5";
  c.n_steps = static_cast<std::int64_t>(s.drainage.pc_steps.size());

  // DEM model and state (not in rigid mode)
  if (!s.rigid) {
    c.model = make_model(packing, s.materials, s.dem);
    c.state = make_state(c.model, packing);
  }
  c.rigid_position = packing.position;

  // Resume: DEM state, drainage state and finished steps from the checkpoint
  const bool resumed = c.options.resume && c.files && std::filesystem::exists(c.checkpoint_path);
  if (resumed) {
    read_checkpoint(c);
  } else if (!s.rigid && s.settle) {
    // Settling (new runs): equilibrium under gravity alone, pc = 0, before the first step;
    // the strain reference h0 is the settled height; bonds broken here are cracks too
    c.state.external_force.assign(packing.size(), Vec3::Zero());
    StepRecord settle;
    equilibrate_stage(c, settle, false);
    c.speeds.clear();
    c.meta.settle_steps = settle.equilibrium_steps;
    c.meta.settle_converged = settle.converged;
    c.cracks.update(c.state.cracks);
    for (int mode = 0; mode < 2; ++mode)
      for (int mat = 0; mat < 2; ++mat)
        c.meta.settle_cracks[static_cast<std::size_t>(2 * mode + mat)] =
            c.cracks.step.count[static_cast<std::size_t>(mode)][static_cast<std::size_t>(mat)];
    c.meta.settle_crack_area = c.cracks.step.area;
    if (!c.options.quiet)
      std::fprintf(stderr, "settle (gravity, pc = 0): %lld DEM steps%s, %lld bonds broken\n",
                   static_cast<long long>(settle.equilibrium_steps),
                   settle.converged ? "" : " (cap: not in equilibrium)",
                   static_cast<long long>(c.cracks.step.total()));
  }
  if (!resumed) release_side_walls(c);
  c.cracks.n_seen = s.rigid ? 0 : c.state.cracks.size();

  // Pore network of the current positions (a resumed run's phases belong to it)
  const auto t0 = Clock::now();
  Vec3 lo, hi;
  pore_network_box(c, lo, hi);
  PoreNetworkSettings ps;
  ps.wall_throat_radius = c.s.wall_throat_radius;
  c.net = build_pore_network(c.positions(), packing.radius, lo, hi, ps);
  c.textural = textural_groups(packing, s.textural);
  c.textural_count = apply_textural_pores(c.net, c.textural);
  c.t_network_first = seconds_since(t0);
  if (resumed) {
    if (c.ds.phase.size() != static_cast<std::size_t>(c.net.n_pores()))
      fail(c.checkpoint_path.string(), "drainage/phase", std::to_string(c.ds.phase.size()) + " pores",
           std::to_string(c.net.n_pores()) + " pores of the rebuilt network");
  } else {
    c.ds = saturated_state(c.net, s.drainage);
    surface_heights(c, c.h0_surface, c.h0_laser);
    c.h0 = s.strain == StrainObservable::kLaser ? c.h0_laser : c.h0_surface;
    c.classes = observe::throat_classes(c.net.throat_radius);
    init_layers(c);
  }
  c.section_z = 0.5 * (packing.box_lo.z() + c.h0);

  // Provenance of the outputs
  runfile::RunMeta& m = c.meta;
  m.packing_source = c.options.packing_source;
  m.packing_hash = c.options.packing_hash;
  m.settings_toml = c.settings_text;
  m.version = version_string();
  m.packing_seed = packing.seed;
  m.packing_preset = packing.preset;
  m.n_particles = static_cast<std::int64_t>(packing.size());
  m.n_bonds = static_cast<std::int64_t>(packing.bonds.size());
  m.initial_height = c.h0;
  m.throat_class_count = c.classes;
  m.rigid = s.rigid;
  m.observables = true;
  m.n_pc_steps = c.n_steps;
}

}  // namespace drilos::core::run
