// The coupled drainage loop (see drainage_run.hpp). One pressure step reads as its stages:
//   invade → fluid_forces (+ bridges) → equilibrate → rebuild network → transfer_state →
//   observe → write outputs and checkpoint.
#include "drilos/core/drainage_run.hpp"

#include <algorithm>
#include <span>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/base/hash.hpp"
#include "drilos/core/version.hpp"
#include "observe.hpp"
#include "run_file.hpp"

namespace drilos::core {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Mean and spread of particle speeds over all (particle, sample) pairs (Welford).
struct SpeedAccumulator {
  std::int64_t n = 0;
  double mean = 0.0, m2 = 0.0;
  void add(const std::vector<Vec3>& v) {
    for (const Vec3& x : v) {
      const double s = x.norm();
      ++n;
      const double d = s - mean;
      mean += d / static_cast<double>(n);
      m2 += d * (s - mean);
    }
  }
  double stddev() const { return n > 1 ? std::sqrt(m2 / static_cast<double>(n)) : 0.0; }
};

struct EquilibriumOutcome {
  std::int64_t steps = 0;
  bool converged = false;
  double ratio = 0.0;      // mean unbalanced-force ratio at the end
  double max_ratio = 0.0;  // largest particle resultant / mean contact force at the end
};

// Largest displacement since `anchor` relative to the particle radius [-].
double max_relative_displacement(const std::vector<Vec3>& pos, const std::vector<Vec3>& anchor,
                                 const std::vector<double>& radius) {
  double worst = 0.0;
  for (std::size_t i = 0; i < pos.size(); ++i)
    worst = std::max(worst, (pos[i] - anchor[i]).squaredNorm() / (radius[i] * radius[i]));
  return std::sqrt(worst);
}

// DEM steps until equilibrium: the mean unbalanced-force ratio below the tolerance and no
// particle above the max-force bound (checked every check_interval steps, after min_steps),
// or the cap; speeds sampled at every check. With `update` (fluid forces that follow the
// grains): at a check where a particle has moved more than fluid_update_displacement × its
// radius since the last update, `update` rebuilds the forces and the equilibration goes on.
EquilibriumOutcome equilibrate_sampled(const Model& model, State& state, const SimulationSettings& s,
                                       SpeedAccumulator& speeds, const std::vector<double>& radius,
                                       const std::function<void()>& update) {
  EquilibriumOutcome out;
  const bool follow = update && s.fluid_update_displacement > 0.0;
  std::vector<Vec3> anchor;
  if (follow) anchor = state.position;
  while (out.steps < s.equilibrium_max_steps) {
    const std::int64_t n = std::min(s.equilibrium_check_interval, s.equilibrium_max_steps - out.steps);
    steps(model, state, n);
    out.steps += n;
    speeds.add(state.velocity);
    const bool checked = out.steps >= s.equilibrium_min_steps;
    if (checked) {
      out.ratio = unbalanced_force_ratio(model, state);
      out.max_ratio = max_unbalanced_force_ratio(model, state);
    }
    if (follow && out.steps < s.equilibrium_max_steps &&
        max_relative_displacement(state.position, anchor, radius) > s.fluid_update_displacement) {
      update();
      anchor = state.position;
      continue;
    }
    if (checked && out.ratio < s.equilibrium_tolerance && out.max_ratio < s.equilibrium_max_force_ratio) {
      out.converged = true;
      break;
    }
  }
  if (s.equilibrium_max_steps == 0) {
    out.converged = true;
  }
  return out;
}

// The network box: the packing box, its top raised if a sphere has risen above it.
Vec3 network_top(const std::vector<Vec3>& pos, const std::vector<double>& rad, const Vec3& hi) {
  Vec3 top = hi;
  for (std::size_t i = 0; i < pos.size(); ++i)
    if (pos[i].z() >= hi.z()) top.z() = std::max(top.z(), pos[i].z() + rad[i]);
  return top;
}

// Pore network of the current positions; `forces_only`: without the throat radii (a rebuild
// for the fluid forces during an equilibration, which invade() refuses).
PoreNetwork build_network(const std::vector<Vec3>& pos, const std::vector<double>& rad, const Vec3& lo,
                          const Vec3& hi, bool forces_only = false) {
  PoreNetworkSettings ps;
  ps.compute_throat_radii = !forces_only;
  return build_pore_network(pos, rad, lo, network_top(pos, rad, hi), ps);
}

// Adapter over transfer_state(), which gives water to a new pore outside the old network: the
// only such space is above the old box top (the box grows when a sphere rises above it), which
// is open to the air reservoir. Without this a sphere thrown up from the surface sits in a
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

observe::Pores pores_view(const PoreNetwork& net, const std::vector<std::uint8_t>& phase) {
  observe::Pores p;
  p.centre = net.pore_centre;
  p.volume = net.pore_volume;
  p.faces = net.pore_faces;
  p.throat_pores = net.throat_pores;
  p.throat_radius = net.throat_radius;
  p.throat_area = net.throat_area;
  p.water = phase;  // kWater = 1, kAir = 0
  return p;
}

std::uint64_t run_hash(const std::vector<Vec3>& pos, const DrainageState& ds, std::uint64_t dem_hash) {
  Hasher h;
  h.value(dem_hash);
  for (const Vec3& x : pos) h.bytes(x.data(), 3 * sizeof(double));
  h.add(std::span<const std::uint8_t>(ds.phase));
  h.add(std::span<const std::uint8_t>(ds.trapped));
  return h.digest();
}

// Crack counts of the records from `first` on: [tensile-matrix, tensile-coating,
// shear-matrix, shear-coating] and their area.
void count_cracks(const std::vector<CrackRecord>& cracks, std::size_t first,
                  std::array<std::int64_t, 4>& count, double& area) {
  count = {};
  area = 0.0;
  for (std::size_t k = first; k < cracks.size(); ++k) {
    const int mode = cracks[k].mode == CrackMode::kShear ? 1 : 0;
    const int mat = cracks[k].material == kCoating ? 1 : 0;
    ++count[static_cast<std::size_t>(2 * mode + mat)];
    area += cracks[k].area_m2;
  }
}

bool wants_frame(const SimulationSettings& s, std::int64_t step) {
  if (s.frame_every > 0 && step % s.frame_every == 0) return true;
  return std::find(s.frames.begin(), s.frames.end(), step) != s.frames.end();
}

// Checkpoint: everything needed to continue after `steps.size()` finished steps.
void write_checkpoint(const std::filesystem::path& path, const SimulationSettings& s,
                      const RunOptions& o, const std::string& settings_text, const State* dem,
                      const std::vector<Vec3>& positions, const DrainageState& ds,
                      const std::vector<StepRecord>& steps, double h0,
                      const std::array<std::int64_t, 4>& classes, std::int64_t settle_steps,
                      bool settle_converged) {
  AtomicFile out(path);
  {
    auto f = h5::File::create(out.temp_path());
    f.set_attr("/", "next_step", static_cast<std::int64_t>(steps.size()));
    f.set_attr("/", "packing_hash", o.packing_hash);
    f.set_attr("/", "settings_toml", settings_text);
    f.set_attr("/", "rigid", static_cast<std::int64_t>(s.rigid ? 1 : 0));
    if (dem) save_state(*dem, f, "dem_state");
    std::vector<double> flat(3 * positions.size());
    for (std::size_t i = 0; i < positions.size(); ++i)
      for (int a = 0; a < 3; ++a) flat[3 * i + static_cast<std::size_t>(a)] = positions[i][a];
    f.write<double>("positions", flat.data(), {positions.size(), 3}, "m");
    f.write<std::uint8_t>("drainage/phase", ds.phase, "1");
    f.write<std::uint8_t>("drainage/trapped", ds.trapped, "1");
    f.write<double>("drainage/trap_pc", ds.trap_pc, "Pa");
    f.write<std::uint8_t>("drainage/in_reservoir", ds.in_reservoir, "1");
    f.write<double>("drainage/pc", std::vector<double>{ds.pc}, "Pa");
    runfile::write_steps(f, "steps", steps);
    f.write<double>("run/initial_height", std::vector<double>{h0}, "m");
    f.write<std::int64_t>("run/settle", std::vector<std::int64_t>{settle_steps, settle_converged ? 1 : 0}, "1");
    f.write<std::int64_t>("run/throat_class_count",
                          std::vector<std::int64_t>(classes.begin(), classes.end()), "1");
  }
  out.commit();
}

}  // namespace

std::string curve_csv(const std::vector<StepRecord>& steps) { return runfile::curve_csv(steps); }

RunResult run_drainage(const Packing& packing, const SimulationSettings& settings,
                       const RunOptions& options) {
  validate(settings);
  const SimulationSettings& s = settings;
  const std::string src = options.packing_source.empty() ? "packing" : options.packing_source;
  if (packing.size() == 0) fail(src, "particles", "an empty packing", "at least one sphere");
  if (packing.position.size() != packing.size())
    fail(src, "positions", std::to_string(packing.position.size()), std::to_string(packing.size()));
  const Vec3 lo = packing.box_lo, hi = packing.box_hi;
  if (!((hi - lo).minCoeff() > 0.0)) fail(src, "box", "an empty box", "box_hi > box_lo on every axis");
  const std::string settings_text = settings_toml(s);
  const bool files = !options.out_dir.empty();
  const auto checkpoint_path = options.out_dir / "checkpoint.h5";

  // DEM model and state (not in rigid mode)
  Model model;
  State state;
  if (!s.rigid) {
    model = make_model(packing, s.materials, s.dem);
    state = make_state(model, packing);
  }
  std::vector<Vec3> rigid_position = packing.position;
  const auto positions = [&]() -> const std::vector<Vec3>& {
    return s.rigid ? rigid_position : state.position;
  };
  // Grains the laser sees as the sample's surface (rigid mode: all). A grain knocked loose
  // and in free flight is not: one that touches no grain and no wall and moves fast enough
  // to cross its own radius within 1000 time steps is left out of the laser line.
  std::vector<std::uint8_t> surface;
  const auto surface_mask = [&]() -> std::span<const std::uint8_t> {
    if (s.rigid) return {};
    surface.assign(packing.size(), 0);
    for (std::size_t i = 0; i < packing.size(); ++i)
      surface[i] = state.velocity[i].norm() * 1000.0 * state.dt_s < packing.radius[i] ? 1 : 0;
    const Contacts& c = state.contacts;
    for (std::size_t k = 0; k < c.flags.size(); ++k)
      if (c.flags[k] & kTouching) surface[static_cast<std::size_t>(c.i[k])] = surface[static_cast<std::size_t>(c.j[k])] = 1;
    for (int w = 0; w < 6; ++w) {
      const Wall& wall = state.walls[static_cast<std::size_t>(w)];
      if (wall.mode == WallMode::kOff) continue;
      const int axis = w / 2;
      const double inward = (w % 2 == 0) ? 1.0 : -1.0;  // xmin, xmax, ymin, ... (YADE order)
      for (std::size_t i = 0; i < packing.size(); ++i)
        if (packing.radius[i] - inward * (state.position[i][axis] - wall.position_m) > 0.0) surface[i] = 1;
    }
    return surface;
  };

  DrainageState ds;
  std::vector<StepRecord> records;
  double h0 = 0.0;
  std::array<std::int64_t, 4> classes{};
  observe::Observer observer;

  // Resume: DEM state, drainage state and finished steps from the checkpoint
  bool resumed = false;
  std::int64_t resumed_settle_steps = 0;
  bool resumed_settle_converged = true;
  if (options.resume && files && std::filesystem::exists(checkpoint_path)) {
    const auto f = h5::File::open(checkpoint_path);
    const std::string where = checkpoint_path.string();
    if (f.attr_string("/", "packing_hash") != options.packing_hash)
      fail(where, "packing_hash", f.attr_string("/", "packing_hash"),
           options.packing_hash + " (the packing of this run)");
    if (f.attr_string("/", "settings_toml") != settings_text)
      fail(where, "settings_toml", "settings of another run", "the settings of this run");
    if (!s.rigid) state = load_state(model, f, "dem_state");
    const auto flat = f.read<double>("positions");
    if (flat.size() != 3 * packing.size())
      fail(where, "positions", std::to_string(flat.size() / 3) + " particles", std::to_string(packing.size()));
    for (std::size_t i = 0; i < packing.size(); ++i)
      rigid_position[i] = Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
    ds.phase = f.read<std::uint8_t>("drainage/phase");
    ds.trapped = f.read<std::uint8_t>("drainage/trapped");
    ds.trap_pc = f.read<double>("drainage/trap_pc");
    ds.in_reservoir = f.read<std::uint8_t>("drainage/in_reservoir");
    ds.pc = f.read<double>("drainage/pc").at(0);
    records = runfile::read_steps(f, "steps");
    h0 = f.read<double>("run/initial_height").at(0);
    const auto cc = f.read<std::int64_t>("run/throat_class_count");
    for (std::size_t k = 0; k < 4; ++k) classes[k] = cc.at(k);
    resumed = true;
    const auto st = f.read<std::int64_t>("run/settle");
    resumed_settle_steps = st.at(0);
    resumed_settle_converged = st.at(1) != 0;
  }

  // Settling (new runs): equilibrium under gravity alone, pc = 0, before the first step; the
  // strain reference h0 is the settled height
  std::int64_t settle_steps = resumed_settle_steps;
  bool settle_converged = resumed_settle_converged;
  if (!resumed && !s.rigid && s.settle) {
    state.external_force.assign(packing.size(), Vec3::Zero());
    SpeedAccumulator ignored;
    const EquilibriumOutcome eq = equilibrate_sampled(model, state, s, ignored, packing.radius, nullptr);
    settle_steps = eq.steps;
    settle_converged = eq.converged;
    if (!options.quiet)
      std::fprintf(stderr, "settle (gravity, pc = 0): %lld DEM steps%s\n", static_cast<long long>(eq.steps),
                   eq.converged ? "" : " (cap: not in equilibrium)");
  }

  // Pore network of the current positions (the saved phases belong to it)
  auto t_net = Clock::now();
  PoreNetwork net = build_network(positions(), packing.radius, lo, hi);
  double t_network_first = seconds_since(t_net);
  if (resumed) {
    if (ds.phase.size() != static_cast<std::size_t>(net.n_pores()))
      fail(checkpoint_path.string(), "drainage/phase", std::to_string(ds.phase.size()) + " pores",
           std::to_string(net.n_pores()) + " pores of the rebuilt network");
  } else {
    ds = saturated_state(net, s.drainage);
    const observe::Particles settled{positions(), packing.radius, packing.aggregate, packing.material,
                                     surface_mask()};
    h0 = observer.height(settled, lo, hi, s.laser_points, s.laser_lines);
    classes = observe::throat_classes(net.throat_radius);
  }
  std::size_t cracks_seen = s.rigid ? 0 : state.cracks.size();
  const double section_z = 0.5 * (lo.z() + h0);

  // Scratch reused across steps
  std::vector<Vec3> fluid;
  std::vector<std::array<std::int32_t, 2>> edges;
  std::vector<std::uint8_t> phase_before, trapped_before, phase_invaded;  // for on_step
  const auto n_steps = static_cast<std::int64_t>(s.drainage.pc_steps.size());
  std::int64_t done_here = 0;

  runfile::RunMeta meta;
  meta.packing_source = options.packing_source;
  meta.packing_hash = options.packing_hash;
  meta.settings_toml = settings_text;
  meta.version = version_string();
  meta.packing_seed = packing.seed;
  meta.packing_preset = packing.preset;
  meta.n_particles = static_cast<std::int64_t>(packing.size());
  meta.n_bonds = static_cast<std::int64_t>(packing.bonds.size());
  meta.initial_height = h0;
  meta.throat_class_count = classes;
  meta.rigid = s.rigid;
  meta.observables = observe::have_observables();
  meta.n_pc_steps = n_steps;
  meta.settle_steps = settle_steps;
  meta.settle_converged = settle_converged;

  for (std::int64_t k = static_cast<std::int64_t>(records.size()); k < n_steps; ++k) {
    if (options.stop_after >= 0 && done_here >= options.stop_after) break;
    StepRecord r;
    r.step = k;
    r.pc = s.drainage.pc_steps[static_cast<std::size_t>(k)];
    r.t_triangulation = t_network_first;
    t_network_first = 0.0;

    // 1. Invasion with trapping at this pc
    if (options.on_step) {
      phase_before = ds.phase;
      trapped_before = ds.trapped;
    }
    auto t0 = Clock::now();
    const InvasionReport inv = invade(net, ds, r.pc, s.drainage);
    r.t_invasion = seconds_since(t0);
    if (options.on_step) phase_invaded = ds.phase;
    r.n_invaded = inv.n_invaded;
    r.breakthrough = inv.breakthrough;

    // 2. Fluid forces: pore pressures and menisci, plus pendular bridges in drained regions
    t0 = Clock::now();
    BridgeSolver bridge_solver(r.pc, s.drainage.surface_tension, s.bridge_law);  // tables kept for the step
    const auto evaluate_forces = [&] {
      fluid_forces(net, ds, fluid);
      fluid.resize(packing.size(), Vec3::Zero());
      r.n_bridges = 0;
      r.bridge_force = 0.0;
      if (s.bridges) {
        dry_edges(net, ds.phase, edges);
        const BridgeSummary b = add_bridge_forces(edges, positions(), packing.radius, bridge_solver, fluid);
        r.n_bridges = b.n_bridges;
        r.bridge_force = b.total_force;
      }
      r.fluid_force = Vec3::Zero();
      for (const Vec3& f : fluid) r.fluid_force += f;
    };
    evaluate_forces();
    r.t_forces = seconds_since(t0);

    // Rebuilds the network from the current positions; new pores inherit the phase of the
    // old pore holding their centre; reservoirs and trapping re-evaluated
    const auto rebuild_network = [&](bool forces_only) {
      auto t1 = Clock::now();
      PoreNetwork next = build_network(state.position, packing.radius, lo, hi, forces_only);
      r.t_triangulation += seconds_since(t1);
      t1 = Clock::now();
      ds = transfer_state(net, ds, next, s.drainage);
      air_above_old_top(net, next, ds, s.drainage);
      net = std::move(next);
      r.t_invasion += seconds_since(t1);
    };

    // 3. Mechanical equilibrium under the fluid forces. They are held constant (PHYSICS §5)
    //    while the grains stay within fluid_update_displacement × R of the positions the
    //    network was built from; beyond, the network is rebuilt (forces only: no throat
    //    radii; the invasion stays once per step, as in the paper), phases transferred and
    //    the forces re-evaluated, and the equilibration goes on.
    SpeedAccumulator speeds;
    if (!s.rigid) {
      t0 = Clock::now();
      state.external_force = fluid;
      state.stage = static_cast<std::int32_t>(k);
      double t_network = 0.0;
      const auto update = [&] {
        const auto t1 = Clock::now();
        rebuild_network(true);
        const auto t2 = Clock::now();
        evaluate_forces();
        r.t_forces += seconds_since(t2);
        state.external_force = fluid;
        ++r.network_updates;
        t_network += seconds_since(t1);
      };
      const EquilibriumOutcome eq = equilibrate_sampled(model, state, s, speeds, packing.radius,
                                                        s.retriangulate ? std::function<void()>(update) : nullptr);
      r.equilibrium_steps = eq.steps;
      r.converged = eq.converged;
      r.unbalanced_ratio = eq.ratio;
      r.max_force_ratio = eq.max_ratio;
      r.time_s = state.time_s;
      for (int w = 0; w < 6; ++w) r.wall_force[static_cast<std::size_t>(w)] = state.walls[static_cast<std::size_t>(w)].force_N;
      r.t_dem = seconds_since(t0) - t_network;

      // 4. Re-triangulate the moved packing for the observables and the next step
      if (s.retriangulate) rebuild_network(false);
    }
    r.speed_mean = speeds.mean;
    r.speed_std = speeds.stddev();

    // 5. Observe
    t0 = Clock::now();
    r.saturation = saturation(net, ds, s.drainage);
    std::int64_t trapped = 0;
    for (std::size_t p = 0; p < ds.phase.size(); ++p)
      trapped += ds.phase[p] == kWater && ds.trapped[p] ? 1 : 0;
    r.n_trapped_water = trapped;
    const observe::Particles parts{positions(), packing.radius, packing.aggregate, packing.material,
                                   surface_mask()};
    observe::Settings os;
    os.laser_points = s.laser_points;
    os.laser_lines = s.laser_lines;
    os.permeability = s.permeability;
    os.tortuosity = s.tortuosity;
    os.section = s.section;
    os.section_pixel = s.section_pixel_m;
    os.section_z = section_z;
    os.particle_density = s.materials[0].density_kg_m3;
    const observe::Result ob = observer.observe(parts, pores_view(net, ds.phase), lo, hi, os);
    r.height = ob.height;
    r.strain = -std::log1p((ob.height - h0) / h0);  // true strain ln(h0/h), shrinkage > 0 (seed Eq. 7)
    r.porosity = ob.porosity;
    r.permeability = ob.permeability;
    r.tortuosity = ob.tortuosity;
    r.section_inter_area = ob.section_inter_area;
    if (!s.rigid) {
      count_cracks(state.cracks, cracks_seen, r.cracks_new, r.crack_area_new);
      cracks_seen = state.cracks.size();
    }
    const StepRecord* prev = records.empty() ? nullptr : &records.back();
    for (std::size_t m = 0; m < 4; ++m) r.cracks_cum[m] = (prev ? prev->cracks_cum[m] : 0) + r.cracks_new[m];
    r.crack_area_cum = (prev ? prev->crack_area_cum : 0.0) + r.crack_area_new;
    r.t_observe = seconds_since(t0);
    records.push_back(r);
    ++done_here;
    if (options.on_step)
      options.on_step(StepView{records.back(), net, ds, positions(), phase_before, trapped_before,
                               phase_invaded});

    // 6. Outputs and checkpoint, atomically, after every step
    if (files) {
      meta.completed = static_cast<std::int64_t>(records.size()) == n_steps;
      if (wants_frame(s, k)) {
        std::vector<Vec3> disp(packing.size());
        for (std::size_t i = 0; i < packing.size(); ++i) disp[i] = positions()[i] - packing.position[i];
        std::vector<std::int32_t> broken(packing.size(), 0);
        if (!s.rigid)
          for (std::size_t b = 0; b < model.n_bonds(); ++b)
            if (state.bond_broken[b]) {
              ++broken[static_cast<std::size_t>(model.bond_i[b])];
              ++broken[static_cast<std::size_t>(model.bond_j[b])];
            }
        char name[64];
        std::snprintf(name, sizeof name, "%04lld.vtp", static_cast<long long>(k));
        std::filesystem::create_directories(options.out_dir / "frames");
        observe::write_frames((options.out_dir / "frames" / ("particles_" + std::string(name))).string(),
                              (options.out_dir / "frames" / ("pores_" + std::string(name))).string(),
                              parts, disp, fluid, broken, pores_view(net, ds.phase));
      }
      runfile::write_run_h5(options.out_dir / "run.h5", records, meta);
      write_text_atomic(options.out_dir / "curve.csv", runfile::curve_csv(records));
      write_checkpoint(checkpoint_path, s, options, settings_text, s.rigid ? nullptr : &state,
                       positions(), ds, records, h0, classes, settle_steps, settle_converged);
    }
    if (!options.quiet)
      std::fprintf(stderr, "step %lld/%lld  pc %.0f Pa  Sw %.4f  strain %.3e  DEM steps %lld%s\n",
                   static_cast<long long>(k + 1), static_cast<long long>(n_steps), r.pc, r.saturation,
                   r.strain, static_cast<long long>(r.equilibrium_steps), r.converged ? "" : " (cap)");
  }

  RunResult out;
  out.steps = records;
  out.completed = static_cast<std::int64_t>(records.size()) == n_steps;
  out.initial_height = h0;
  out.throat_class_count = classes;
  std::int64_t total = 0;
  for (auto c : classes) total += c;
  for (std::size_t m = 0; m < 4; ++m)
    out.throat_class_fraction[m] = total ? static_cast<double>(classes[m]) / static_cast<double>(total) : 0.0;
  out.final_hash = run_hash(positions(), ds, s.rigid ? 0 : state_hash(state));
  out.final_phase = ds.phase;
  out.final_position = positions();
  // A run resumed after it had finished still rewrites its outputs (idempotent)
  if (files && done_here == 0 && out.completed) {
    meta.completed = true;
    runfile::write_run_h5(options.out_dir / "run.h5", records, meta);
    write_text_atomic(options.out_dir / "curve.csv", runfile::curve_csv(records));
  }
  return out;
}

}  // namespace drilos::core
