// Stage 2 of a pressure step: the fluid forces on the grains (seed Eq. 2–6): pore pressures
// integrated over the sphere surfaces, meniscus forces on air–water throats, and pendular
// bridges at dry contacts (Yuan & Chareyre 2021). All of them land in one buffer, c.fluid,
// which the DEM holds as an external force; the same call serves the forces' updates during
// an equilibration (stage 3). Membrane side walls get their targets here too: each carries
// exactly the fluid's pull on it, so the sides are unconfined (run_context.hpp).
#include "run_context.hpp"

namespace drilos::core::run {
namespace {

// Target stress of each membrane side wall [Pa]: pc × its water-wetted area over its area,
// i.e. the compressive force with which the fluid pulls it in (fluid_wall is that pull).
void set_membrane_targets(Context& c) {
  if (c.s.rigid || c.s.lateral != LateralBoundary::kMembrane) return;
  Vec3 lo, hi;
  network_box(c, lo, hi);
  for (int w = 0; w < 4; ++w) {
    Wall& wall = c.state.walls[static_cast<std::size_t>(w)];
    if (wall.mode != WallMode::kStress) continue;
    const int axis = w / 2;
    const double outward = (w % 2 == 0) ? -1.0 : 1.0;
    const int e = 1 - axis;  // the other horizontal axis
    const double area = (hi[e] - lo[e]) * (hi.z() - lo.z());
    const double pull = -outward * c.fluid_wall[static_cast<std::size_t>(w)][axis];  // [N] inwards
    wall.target_stress_Pa = area > 0.0 ? std::max(0.0, pull) / area : 0.0;
  }
}

// The sand's frictional reaction under a laterally unconfined sample: the net horizontal fluid
// force and its torque about the vertical axis (small discretisation residues: they vanish
// for a symmetric sample) are taken out, in proportion to mass, so that they cannot drive the
// sample across the frictionless bottom wall: between membranes that carry no load (air on the
// sides) nothing else would stop such a drift, a zero-stiffness mode of the sample.
void balance_horizontal(Context& c) {
  const auto& x = c.positions();
  const auto& m = c.model.mass;
  auto& f = c.fluid;
  double M = 0.0;
  Vec3 xc = Vec3::Zero(), F = Vec3::Zero();
  for (std::size_t i = 0; i < f.size(); ++i) {
    M += m[i];
    xc += m[i] * x[i];
    F += f[i];
  }
  if (!(M > 0.0)) return;
  xc /= M;
  double T = 0.0, I = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double dx = x[i].x() - xc.x(), dy = x[i].y() - xc.y();
    T += dx * (f[i].y() - m[i] / M * F.y()) - dy * (f[i].x() - m[i] / M * F.x());
    I += m[i] * (dx * dx + dy * dy);
  }
  const double alpha = I > 0.0 ? T / I : 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double dx = x[i].x() - xc.x(), dy = x[i].y() - xc.y();
    f[i].x() -= m[i] / M * F.x() - alpha * m[i] * dy;
    f[i].y() -= m[i] / M * F.y() + alpha * m[i] * dx;
  }
}

}  // namespace

void fluid_forces_stage(Context& c, StepRecord& r, bool after_move) {
  const auto t0 = Clock::now();
  const std::size_t n = c.packing.size();
  if (after_move) c.field.update(c.net, c.moved_geometry);
  else c.field.assemble(c.net, c.ds);
  c.fluid = c.field.force();
  c.fluid_wall = c.field.wall_force();
  c.fluid.resize(n, Vec3::Zero());
  // Pendular bridges where the pores around a contact have drained; one solver per pc
  r.n_bridges = 0;
  r.bridge_force = 0.0;
  if (c.s.bridges) {
    if (!c.bridge_solver || c.bridge_solver->suction() != c.ds.pc)
      c.bridge_solver.emplace(c.ds.pc, c.s.drainage.surface_tension, c.s.bridge_law);
    if (!after_move) dry_edges(c.net, c.ds.phase, c.edges);  // a move keeps cells and phases
    const BridgeSummary b = add_bridge_forces(c.edges, c.positions(), c.packing.radius, *c.bridge_solver, c.fluid);
    r.n_bridges = b.n_bridges;
    r.bridge_force = b.total_force;
  }
  if (!c.s.rigid && c.s.lateral == LateralBoundary::kMembrane) balance_horizontal(c);
  r.fluid_force = Vec3::Zero();
  for (const Vec3& f : c.fluid) r.fluid_force += f;
  if (!c.s.rigid) c.state.external_force = c.fluid;
  set_membrane_targets(c);
  r.t_forces += seconds_since(t0);
}

}  // namespace drilos::core::run
