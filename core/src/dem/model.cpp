// Building the constant Model from a Packing, and the initial State (validated once).
#include <algorithm>
#include <limits>
#include <cmath>
#include <numbers>
#include <sstream>

#include "dem/dem_internal.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/random.hpp"

namespace drilos::core {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

std::string source_name(const Packing& p) {
  return p.preset.empty() ? std::string("packing") : "packing '" + p.preset + "'";
}

void check_material(const MaterialParams& m, std::size_t id) {
  const std::string where = "materials[" + std::to_string(id) + "].";
  const auto bad = [&](const char* key, double v, const char* expected) {
    fail("dem model", where + key, num(v), expected);
  };
  if (!(std::isfinite(m.young_Pa) && m.young_Pa > 0.0)) bad("young_Pa", m.young_Pa, "a finite value > 0 Pa");
  if (!(std::isfinite(m.stiffness_ratio) && m.stiffness_ratio >= 0.0))
    bad("stiffness_ratio", m.stiffness_ratio, "a finite value >= 0");
  if (!(std::isfinite(m.bond_strength_Pa) && m.bond_strength_Pa >= 0.0))
    bad("bond_strength_Pa", m.bond_strength_Pa, "a finite value >= 0 Pa");
  if (m.cohesion_Pa && !(std::isfinite(*m.cohesion_Pa) && *m.cohesion_Pa >= 0.0))
    bad("cohesion_Pa", *m.cohesion_Pa, "a finite value >= 0 Pa");
  if (!(m.friction_deg >= 0.0 && m.friction_deg < 90.0)) bad("friction_deg", m.friction_deg, "0 <= value < 90 deg");
  if (m.residual_friction_deg && !(*m.residual_friction_deg >= 0.0 && *m.residual_friction_deg < 90.0))
    bad("residual_friction_deg", *m.residual_friction_deg, "0 <= value < 90 deg");
  if (!(std::isfinite(m.density_kg_m3) && m.density_kg_m3 > 0.0))
    bad("density_kg_m3", m.density_kg_m3, "a finite value > 0 kg m^-3");
  if (!(std::isfinite(m.weibull_shape) && m.weibull_shape > 0.0))
    bad("weibull_shape", m.weibull_shape, "a finite value > 0");
}

void check_settings(const DemSettings& s) {
  const auto bad = [](const char* key, double v, const char* expected) {
    fail("dem settings", std::string("DemSettings.") + key, num(v), expected);
  };
  if (!(s.local_damping >= 0.0 && s.local_damping < 1.0)) bad("local_damping", s.local_damping, "0 <= value < 1");
  if (!(s.dt_safety > 0.0 && s.dt_safety <= 1.0)) bad("dt_safety", s.dt_safety, "0 < value <= 1");
  if (!(std::isfinite(s.fixed_dt_s) && s.fixed_dt_s >= 0.0)) bad("fixed_dt_s", s.fixed_dt_s, "a finite value >= 0 s");
  if (!(std::isfinite(s.verlet_skin_ratio) && s.verlet_skin_ratio > 0.0))
    bad("verlet_skin_ratio", s.verlet_skin_ratio, "a finite value > 0");
  if (!(std::isfinite(s.bond_detection_gap_ratio) && s.bond_detection_gap_ratio >= 0.0))
    bad("bond_detection_gap_ratio", s.bond_detection_gap_ratio, "a finite value >= 0");
  if (!s.gravity_m_s2.allFinite()) bad("gravity_m_s2", s.gravity_m_s2.norm(), "finite components");
  if (!(std::isfinite(s.density_scaling) && s.density_scaling > 0.0))
    bad("density_scaling", s.density_scaling, "a finite value > 0");
  if (!(std::isfinite(s.unloading_stiffness_ratio) && s.unloading_stiffness_ratio >= 1.0))
    bad("unloading_stiffness_ratio", s.unloading_stiffness_ratio, "a finite value >= 1 (1 = elastic)");
  if (s.n_threads < 0) bad("n_threads", s.n_threads, "a value >= 0 (0 = all)");
  if (!(std::isfinite(s.wall_young_Pa) && s.wall_young_Pa >= 0.0))
    bad("wall_young_Pa", s.wall_young_Pa, "a finite value >= 0 Pa (0 = the particle's)");
  if (!(std::isfinite(s.wall_servo_gain) && s.wall_servo_gain > 0.0 && s.wall_servo_gain <= 1.0))
    bad("wall_servo_gain", s.wall_servo_gain, "0 < value <= 1");
  if (!(std::isfinite(s.wall_max_speed_ratio) && s.wall_max_speed_ratio > 0.0))
    bad("wall_max_speed_ratio", s.wall_max_speed_ratio, "a finite value > 0");
  if (!(s.max_step_displacement_ratio > 0.0)) bad("max_step_displacement_ratio", s.max_step_displacement_ratio, "> 0");
}

}  // namespace

Model make_model(const Packing& packing, std::vector<MaterialParams> materials, const DemSettings& settings) {
  const std::string src = source_name(packing);
  const std::size_t n = packing.radius.size();
  // Array sizes
  if (packing.position.size() != n)
    fail(src, "position", std::to_string(packing.position.size()) + " entries",
         std::to_string(n) + " (one per radius)");
  if (packing.material.size() != n)
    fail(src, "material", std::to_string(packing.material.size()) + " entries", std::to_string(n));
  if (!packing.aggregate.empty() && packing.aggregate.size() != n)
    fail(src, "aggregate", std::to_string(packing.aggregate.size()) + " entries", std::to_string(n) + " or none");
  if (n == 0) fail(src, "radius", "no particles", "at least one particle");
  if (n > static_cast<std::size_t>(INT32_MAX)) fail(src, "radius", std::to_string(n) + " particles", "< 2^31");
  if (materials.empty()) fail("dem model", "materials", "none", "parameters for every material id");
  for (std::size_t m = 0; m < materials.size(); ++m) check_material(materials[m], m);
  check_settings(settings);
  for (int a = 0; a < 3; ++a)
    if (!(std::isfinite(packing.box_lo[a]) && std::isfinite(packing.box_hi[a]) && packing.box_hi[a] > packing.box_lo[a]))
      fail(src, std::string("box axis ") + "xyz"[a], "[" + num(packing.box_lo[a]) + ", " + num(packing.box_hi[a]) + "] m",
           "a finite box with box_hi > box_lo");

  Model model;
  model.n_particles = n;
  model.settings = settings;
  model.box_lo = packing.box_lo;
  model.box_hi = packing.box_hi;
  model.radius = packing.radius;
  model.material = packing.material;
  model.aggregate = packing.aggregate.empty() ? std::vector<std::int32_t>(n, -1) : packing.aggregate;
  model.mass.resize(n);
  model.weight_mass.resize(n);
  model.inv_mass.resize(n);
  model.inertia.resize(n);
  model.inv_inertia.resize(n);
  // Particles: radius, position, material; mass ρ 4/3 π R³ (× density scaling), I = 2/5 m R²
  double sum_r = 0.0;
  model.min_radius = packing.radius[0];
  model.max_radius = packing.radius[0];
  for (std::size_t p = 0; p < n; ++p) {
    const double r = packing.radius[p];
    if (!(std::isfinite(r) && r > 0.0))
      fail(src, "particle " + std::to_string(p), "radius " + num(r) + " m", "a finite radius > 0");
    if (!packing.position[p].allFinite())
      fail(src, "particle " + std::to_string(p), "a non-finite position", "finite coordinates in m");
    const std::int32_t mat = packing.material[p];
    if (mat < 0 || static_cast<std::size_t>(mat) >= materials.size())
      fail(src, "particle " + std::to_string(p), "material id " + std::to_string(mat),
           "an id in [0, " + std::to_string(materials.size()) + ") with parameters");
    const double rho = materials[static_cast<std::size_t>(mat)].density_kg_m3;
    const double m_true = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    const double m = m_true * settings.density_scaling;
    model.weight_mass[p] = m_true;
    model.mass[p] = m;
    model.inv_mass[p] = 1.0 / m;
    model.inertia[p] = 0.4 * m * r * r;
    model.inv_inertia[p] = 1.0 / model.inertia[p];
    sum_r += r;
    model.min_radius = std::min(model.min_radius, r);
    model.max_radius = std::max(model.max_radius, r);
  }
  model.mean_radius = sum_r / static_cast<double>(n);
  // Per-particle density scaling: each particle's step √(m / (E R)) raised to the matrix's
  // shortest (DemSettings::match_matrix_time_step)
  if (settings.match_matrix_time_step) {
    const auto step2 = [&](std::size_t p) {  // (critical step)² of a lone contact, kn = E R
      return model.mass[p] / (materials[static_cast<std::size_t>(model.material[p])].young_Pa * packing.radius[p]);
    };
    double target2 = std::numeric_limits<double>::infinity();
    for (std::size_t p = 0; p < n; ++p)
      if (model.material[p] == 0) target2 = std::min(target2, step2(p));
    if (std::isfinite(target2))
      for (std::size_t p = 0; p < n; ++p) {
        const double s = target2 / step2(p);
        if (!(s > 1.0)) continue;
        model.mass[p] *= s;
        model.inv_mass[p] = 1.0 / model.mass[p];
        model.inertia[p] *= s;
        model.inv_inertia[p] = 1.0 / model.inertia[p];
      }
  }
  model.verlet_skin = settings.verlet_skin_ratio * model.mean_radius;

  // Friction tables per material and per pair: tan(min(φa, φb)) (as YADE's Ip2_JCFpm)
  const std::size_t nm = materials.size();
  model.tan_friction.resize(nm);
  model.tan_residual.resize(nm);
  for (std::size_t m = 0; m < nm; ++m) {
    const double phi = materials[m].friction_deg, phir = materials[m].residual_friction_deg.value_or(phi);
    model.tan_friction[m] = std::tan(phi * std::numbers::pi / 180.0);
    model.tan_residual[m] = std::tan(phir * std::numbers::pi / 180.0);
  }
  model.pair_tan_friction.resize(nm * nm);
  model.pair_tan_residual.resize(nm * nm);
  for (std::size_t a = 0; a < nm; ++a)
    for (std::size_t b = 0; b < nm; ++b) {
      model.pair_tan_friction[a * nm + b] = std::min(model.tan_friction[a], model.tan_friction[b]);
      model.pair_tan_residual[a * nm + b] = std::min(model.tan_residual[a], model.tan_residual[b]);
    }

  // Bonds: validated, normalised to i < j, sorted; both materials must be cohesive
  struct B { std::int32_t i, j; double factor; };
  std::vector<B> bonds;
  bonds.reserve(packing.bonds.size());
  for (std::size_t b = 0; b < packing.bonds.size(); ++b) {
    const PackingBond& pb = packing.bonds[b];
    const std::string where = "bond " + std::to_string(b);
    const auto in_range = [&](std::int32_t k) { return k >= 0 && static_cast<std::size_t>(k) < n; };
    if (!in_range(pb.i) || !in_range(pb.j))
      fail(src, where, "particles (" + std::to_string(pb.i) + ", " + std::to_string(pb.j) + ")",
           "indices in [0, " + std::to_string(n) + ")");
    if (pb.i == pb.j) fail(src, where, "particle " + std::to_string(pb.i) + " bonded to itself", "two particles");
    if (!(std::isfinite(pb.strength_factor) && pb.strength_factor >= 0.0))
      fail(src, where, "strength_factor " + num(pb.strength_factor), "a finite factor >= 0");
    const auto& mi = materials[static_cast<std::size_t>(packing.material[static_cast<std::size_t>(pb.i)])];
    const auto& mj = materials[static_cast<std::size_t>(packing.material[static_cast<std::size_t>(pb.j)])];
    if (!mi.cohesive || !mj.cohesive) continue;
    bonds.push_back({std::min(pb.i, pb.j), std::max(pb.i, pb.j), pb.strength_factor});
  }
  std::sort(bonds.begin(), bonds.end(), [](const B& a, const B& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  for (std::size_t b = 1; b < bonds.size(); ++b)
    if (bonds[b].i == bonds[b - 1].i && bonds[b].j == bonds[b - 1].j)
      fail(src, "bonds", "pair (" + std::to_string(bonds[b].i) + ", " + std::to_string(bonds[b].j) + ") twice",
           "each pair at most once");
  const std::size_t nb = bonds.size();
  model.bond_i.resize(nb);
  model.bond_j.resize(nb);
  model.bond_area.resize(nb);
  model.bond_tensile_force.resize(nb);
  model.bond_cohesion_force.resize(nb);
  model.bond_rest_penetration.resize(nb);
  model.bond_offset.assign(n + 1, 0);
  for (std::size_t b = 0; b < nb; ++b) {
    const auto i = static_cast<std::size_t>(bonds[b].i), j = static_cast<std::size_t>(bonds[b].j);
    const auto& mi = materials[static_cast<std::size_t>(model.material[i])];
    const auto& mj = materials[static_cast<std::size_t>(model.material[j])];
    // JCFpm: A = π min(R1, R2)², Fn,max = σt A, Fs,max = c A (× the bond's Weibull factor)
    const double rmin = std::min(model.radius[i], model.radius[j]);
    const double area = std::numbers::pi * rmin * rmin;
    const double sigma_t = std::min(mi.bond_strength_Pa, mj.bond_strength_Pa);
    const double coh = std::min(mi.cohesion_Pa.value_or(mi.bond_strength_Pa), mj.cohesion_Pa.value_or(mj.bond_strength_Pa));
    model.bond_i[b] = bonds[b].i;
    model.bond_j[b] = bonds[b].j;
    model.bond_area[b] = area;
    model.bond_tensile_force[b] = bonds[b].factor * sigma_t * area;
    model.bond_cohesion_force[b] = bonds[b].factor * coh * area;
    // Rest state: the initial penetration (negative for a gap), YADE's initD
    model.bond_rest_penetration[b] =
        model.radius[i] + model.radius[j] - (packing.position[j] - packing.position[i]).norm();
    ++model.bond_offset[i + 1];
  }
  for (std::size_t p = 0; p < n; ++p) model.bond_offset[p + 1] += model.bond_offset[p];
  model.materials = std::move(materials);
  return model;
}

namespace detail {

void size_buffers(const Model& model, State& s) {
  const std::size_t n = model.n_particles;
  s.position.resize(n, Vec3::Zero());
  s.velocity.resize(n, Vec3::Zero());
  s.angular_velocity.resize(n, Vec3::Zero());
  s.force.resize(n, Vec3::Zero());
  s.torque.resize(n, Vec3::Zero());
  s.external_force.resize(n, Vec3::Zero());
  s.reference_position.resize(n, Vec3::Zero());
  s.bond_broken.resize(model.n_bonds(), 0);
  s.bond_rest_penetration.resize(model.n_bonds(), 0.0);
  // 16 doubles per reduction block (wall forces, stiffness, energy, counts, maxima)
  s.scratch_block.assign(n_blocks(n) * 64, 0.0);
  s.scratch_int.assign(n_blocks(n) * 4 + n + 1, 0);
  s.scratch_pack.assign(12 * n + 4, 0.0);  // + 4: room to align to 32 bytes
}

[[noreturn]] void health_fail(const State& state, const char* stage, std::int64_t particle, const std::string& what) {
  throw DemHealthError("dem: step " + std::to_string(state.step) + " (t = " + num(state.time_s) + " s), stage " + stage +
              ": particle " + std::to_string(particle) + ": " + what);
}

}  // namespace detail

State make_state(const Model& model, const Packing& packing) {
  if (packing.radius.size() != model.n_particles || packing.position.size() != model.n_particles)
    fail(source_name(packing), "position", std::to_string(packing.position.size()) + " particles",
         std::to_string(model.n_particles) + " (the model's)");
  State s;
  detail::size_buffers(model, s);
  s.position = packing.position;
  s.bond_rest_penetration = model.bond_rest_penetration;
  // Walls at the box faces: laterals and bottom fixed (frictionless), top free
  for (int w = 0; w < 6; ++w) {
    Wall& wall = s.walls[static_cast<std::size_t>(w)];
    const int a = detail::wall_axis(w);
    wall.position_m = (w % 2 == 0) ? model.box_lo[a] : model.box_hi[a];
    wall.mode = (w == 5) ? WallMode::kOff : WallMode::kFixed;
  }
  s.cracks.reserve(model.n_bonds() / 4 + 16);
  // First neighbour list and time step
  update_neighbours(model, s, true);
  return s;
}

double weibull_strength_factor(Rng& rng, double shape) {
  // σt,bond = σt · X / Γ(1 + 1/k), X ~ Weibull(k, 1): mean factor 1 (docs/physics.md §2)
  return rng.weibull(shape) / std::tgamma(1.0 + 1.0 / shape);
}

std::vector<PackingBond> find_bond_pairs(const Packing& packing, double gap_ratio, std::uint64_t seed,
                                         double weibull_shape) {
  const std::size_t n = packing.radius.size();
  if (packing.position.size() != n || packing.material.size() != n)
    fail(source_name(packing), "position/material", "sizes differ from radius", "one entry per particle");
  if (!(gap_ratio >= 0.0)) fail("find_bond_pairs", "gap_ratio", num(gap_ratio), ">= 0");
  if (!(weibull_shape > 0.0)) fail("find_bond_pairs", "weibull_shape", num(weibull_shape), "> 0");
  double rmax = 0.0;
  for (double r : packing.radius) rmax = std::max(rmax, r);
  CellGrid grid;
  detail::build_grid(packing.position, 2.0 * rmax * (1.0 + gap_ratio), grid);
  const auto same_body = [&](std::size_t i, std::size_t j) {
    const std::int32_t ai = packing.aggregate.empty() ? -1 : packing.aggregate[i];
    const std::int32_t aj = packing.aggregate.empty() ? -1 : packing.aggregate[j];
    if (ai >= 0) return ai == aj;
    return aj < 0 && packing.material[i] == kCoating && packing.material[j] == kCoating;
  };
  std::vector<PackingBond> bonds;
  std::vector<std::int32_t> near;
  for (std::size_t i = 0; i < n; ++i) {
    near.clear();
    detail::for_each_near(grid, packing.position[i], [&](std::int32_t j) {
      if (static_cast<std::size_t>(j) > i) near.push_back(j);
    });
    std::sort(near.begin(), near.end());
    for (std::int32_t j : near) {
      const auto uj = static_cast<std::size_t>(j);
      if (!same_body(i, uj)) continue;
      const double gap = (packing.position[uj] - packing.position[i]).norm() - packing.radius[i] - packing.radius[uj];
      if (gap <= gap_ratio * std::min(packing.radius[i], packing.radius[uj]))
        bonds.push_back({static_cast<std::int32_t>(i), j, 1.0});
    }
  }
  // One independent stream per bond: factors do not depend on how bonds are processed
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    Rng rng(derive_seed(seed, b));
    bonds[b].strength_factor = weibull_strength_factor(rng, weibull_shape);
  }
  return bonds;
}

}  // namespace drilos::core
