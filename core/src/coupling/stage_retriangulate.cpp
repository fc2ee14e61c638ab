// Stage 4 of a pressure step: the pore network of the moved packing (seed §2.2: "the mesh of
// the triangulation was updated according to the particle movement"). Each new pore takes the
// phase of the old pore that held its centre; reservoirs and trapping are re-evaluated at the
// current pc. Also called forces-only (no throat radii) by the equilibration (stage 3), which
// between two such rebuilds moves the network's geometry with the grains (move_network_stage).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "run_context.hpp"

namespace drilos::core::run {
namespace {

// Over transfer_state(), which gives water to a new pore outside the old network: the only
// such space is above the old box top (the box grows when a sphere rises above it), which is
// open to the air reservoir. Without this a sphere thrown up from the surface sits in a
// "water" pore and is pulled further up by suction, without bound.
void air_above_old_top(const PoreNetwork& old_net, const PoreNetwork& net, DrainageState& ds,
                       const DrainageSettings& settings) {
  bool changed = false;
  for (std::int32_t q = 0; q < net.n_pores(); ++q) {
    const auto k = static_cast<std::size_t>(q);
    if (ds.phase[k] != kWater || net.pore_centre[k].z() <= old_net.box_hi.z()) continue;
    ds.phase[k] = kAir;
    ds.trapped[k] = 0;
    ds.trap_pc[k] = 0.0;
    changed = true;
  }
  if (changed) update_trapping(graph_of(net), ds, settings);
}

}  // namespace

void network_box(const Context& c, Vec3& lo, Vec3& hi) {
  lo = c.packing.box_lo;
  hi = c.packing.box_hi;
  // Side and bottom planes where the DEM has walls (membranes move with the sample)
  if (!c.s.rigid)
    for (int w = 0; w < 5; ++w) {
      const Wall& wall = c.state.walls[static_cast<std::size_t>(w)];
      if (wall.mode == WallMode::kOff) continue;
      (w % 2 == 0 ? lo : hi)[w / 2] = wall.position_m;
    }
  // The top raised over any sphere that rose above the box
  const auto& pos = c.positions();
  for (std::size_t i = 0; i < pos.size(); ++i)
    if (pos[i].z() >= c.packing.box_hi.z()) hi.z() = std::max(hi.z(), pos[i].z() + c.packing.radius[i]);
}

CentresPastWalls enclose_centres(const std::vector<Vec3>& x, const std::vector<double>& R,
                                 const std::array<bool, 6>& walled, Vec3& lo, Vec3& hi) {
  CentresPastWalls out;
  for (int f = 0; f < 6; ++f) {
    if (!walled[static_cast<std::size_t>(f)]) continue;
    const int a = f / 2;
    const bool lower = f % 2 == 0;
    const double plane = lower ? lo[a] : hi[a];
    double& bound = lower ? lo[a] : hi[a];
    for (std::size_t i = 0; i < x.size(); ++i) {
      // 1 % of the radius between a centre and the plane that closes the network
      const double need = lower ? x[i][a] - 0.01 * R[i] : x[i][a] + 0.01 * R[i];
      if (!(lower ? need < bound : need > bound)) continue;
      bound = need;
      if (out.count++ == 0) {
        out.particle = static_cast<std::int64_t>(i);
        out.face = f;
        out.depth_m = lower ? plane - x[i][a] : x[i][a] - plane;
      }
    }
  }
  return out;
}

void pore_network_box(Context& c, Vec3& lo, Vec3& hi) {
  network_box(c, lo, hi);
  if (c.s.rigid) return;
  std::array<bool, 6> walled{};
  for (int w = 0; w < 5; ++w) walled[static_cast<std::size_t>(w)] = c.state.walls[static_cast<std::size_t>(w)].mode != WallMode::kOff;
  const CentresPastWalls past = enclose_centres(c.positions(), c.packing.radius, walled, lo, hi);
  if (past.count == 0 || c.wall_crossing_reported) return;
  c.wall_crossing_reported = true;
  const auto i = static_cast<std::size_t>(past.particle);
  const std::string face = face_name(past.face) + (past.face == kFaceZmin ? " (bottom)" : "");
  std::fprintf(stderr,
               "warning: at pc %.6g Pa the centre of particle %zu (R %.3g m) is %.3g m %s the %s wall: the pore "
               "network is closed beyond it (reported once per run)\n",
               c.ds.pc, i, c.packing.radius[i], std::abs(past.depth_m), past.depth_m >= 0.0 ? "past" : "short of",
               face.c_str());
}

void retriangulate_stage(Context& c, StepRecord& r, bool forces_only) {
  auto t0 = Clock::now();
  Vec3 lo, hi;
  pore_network_box(c, lo, hi);
  PoreNetworkSettings ps;
  ps.wall_throat_radius = c.s.wall_throat_radius;
  ps.compute_throat_radii = !forces_only;
  ps.compute_pore_sizes = !forces_only;  // a forces-only network is never invaded or observed
  PoreNetwork next = build_pore_network(c.positions(), c.packing.radius, lo, hi, ps);
  TexturalCount textural = c.textural_count;  // (a forces-only network is never invaded)
  if (!forces_only) textural = apply_textural_pores(next, c.textural);
  r.t_triangulation += seconds_since(t0);
  t0 = Clock::now();
  c.ds = transfer_state(c.net, c.ds, next, c.s.drainage);
  air_above_old_top(c.net, next, c.ds, c.s.drainage);
  c.net = std::move(next);
  c.textural_count = textural;
  r.t_invasion += seconds_since(t0);
}

bool move_network_stage(Context& c, StepRecord& r, const std::vector<Vec3>& geometry_position,
                        const std::vector<std::uint8_t>& moved) {
  const auto t0 = Clock::now();
  Vec3 lo, hi;
  pore_network_box(c, lo, hi);
  PoreNetworkSettings ps;
  ps.wall_throat_radius = c.s.wall_throat_radius;
  const bool kept = move_pore_network(c.net, geometry_position, c.packing.radius, lo, hi, moved, ps, &c.moved_geometry);
  r.t_triangulation += seconds_since(t0);
  return kept;
}

}  // namespace drilos::core::run
