// Diagnostics: critical time step, unbalanced-force ratio, energies, state hash.
#include <algorithm>
#include <cmath>
#include <limits>

#include "dem/dem_internal.hpp"
#include "drilos/base/hash.hpp"

namespace drilos::core {

double critical_time_step(const Model& model, const State& s) {
  using namespace detail;
  const std::size_t n = model.n_particles;
  const Contacts& c = s.contacts;
  const bool have_list = c.offset.size() == n + 1;
  double dt_min = std::numeric_limits<double>::infinity();
  // Per particle: K = Σ kn n⊗n + ks (1 − n⊗n) (diagonal), K_rot = Σ ks R² (1 − n_k²);
  // dt = min √(m / max K_kk), √(I / max K_rot,kk)  (YADE GlobalStiffnessTimeStepper)
#pragma omp parallel for num_threads(thread_count(model)) schedule(static) reduction(min : dt_min)
  for (std::size_t p = 0; p < n; ++p) {
    Vec3 kt = Vec3::Zero(), kr = Vec3::Zero();
    const double rp = model.radius[p];
    bool any = false;
    const auto add = [&](std::size_t k) {
      const auto i = static_cast<std::size_t>(c.i[k]), j = static_cast<std::size_t>(c.j[k]);
      const Vec3 d = s.position[j] - s.position[i];
      const double dist = d.norm();
      const double pen = model.radius[i] + model.radius[j] - dist;
      if (!((c.flags[k] & (kBonded | kBrokenBond)) || pen > 0.0) || dist <= 0.0) return;
      const Vec3 nn = (d / dist).cwiseAbs2();
      const double kn = unloading_normal_stiffness(model, c, k);  // λ kn on a plastic contact
      kt += kn * nn + c.ks[k] * (Vec3::Ones() - nn);
      kr += c.ks[k] * rp * rp * (Vec3::Ones() - nn);
      any = true;
    };
    if (have_list) {
      for (std::int32_t k = c.offset[p]; k < c.offset[p + 1]; ++k) add(static_cast<std::size_t>(k));
      for (std::int32_t q = c.by_j_offset[p]; q < c.by_j_offset[p + 1]; ++q)
        add(static_cast<std::size_t>(c.by_j_contact[static_cast<std::size_t>(q)]));
    }
    for (int w = 0; w < 6; ++w) {
      const Wall& wall = s.walls[static_cast<std::size_t>(w)];
      if (wall.mode == WallMode::kOff) continue;
      const int a = wall_axis(w);
      if (rp - wall_inward(w) * (s.position[p][a] - wall.position_m) > 0.0) {
        kt[a] += wall_stiffness(model, p);
        any = true;
      }
    }
    // A free particle: the stiffness of a contact with an identical sphere, kn = E R
    if (!any) kt = Vec3::Constant(model.materials[static_cast<std::size_t>(model.material[p])].young_Pa * rp);
    double dt_p = std::sqrt(model.mass[p] / kt.maxCoeff());
    const double krm = kr.maxCoeff();
    if (krm > 0.0) dt_p = std::min(dt_p, std::sqrt(model.inertia[p] / krm));
    dt_min = std::min(dt_min, dt_p);
  }
  return dt_min;
}

namespace {

// Mean |contact force| over force-carrying contacts and wall contacts [N]; 0 if none.
double mean_contact_force(const State& s) {
  const Contacts& c = s.contacts;
  double sum_contact = 0.0;
  std::size_t n_contact = 0;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c.flags[k] & kTouching) {
      sum_contact += c.force[k].norm();
      ++n_contact;
    }
  for (const Wall& w : s.walls)
    if (w.mode != WallMode::kOff) {
      sum_contact += w.force_N;  // each wall contact force is normal and ≥ 0
      n_contact += static_cast<std::size_t>(w.n_contacts);
    }
  return n_contact == 0 ? 0.0 : sum_contact / static_cast<double>(n_contact);
}

// resultant / mean contact force, with the conventions of unbalanced_force_ratio()
double force_ratio(double resultant, double mean_contact) {
  if (mean_contact <= 0.0) return resultant > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
  return resultant / mean_contact;
}

}  // namespace

bool is_rattler(const Model& model, const State& s, std::size_t p) {
  using namespace detail;
  const Contacts& c = s.contacts;
  if (c.offset.size() != model.n_particles + 1 || p >= model.n_particles) return false;
  int touching = 0;
  const auto visit = [&](std::size_t k) {
    if (c.flags[k] & kBonded) return false;
    if (c.flags[k] & kTouching) ++touching;
    return true;
  };
  for (std::int32_t k = c.offset[p]; k < c.offset[p + 1]; ++k)
    if (!visit(static_cast<std::size_t>(k))) return false;
  for (std::int32_t q = c.by_j_offset[p]; q < c.by_j_offset[p + 1]; ++q)
    if (!visit(static_cast<std::size_t>(c.by_j_contact[static_cast<std::size_t>(q)]))) return false;
  for (int w = 0; w < 6; ++w) {
    const Wall& wall = s.walls[static_cast<std::size_t>(w)];
    if (wall.mode == WallMode::kOff) continue;
    const int a = wall_axis(w);
    if (model.radius[p] - wall_inward(w) * (s.position[p][a] - wall.position_m) > 0.0) ++touching;
  }
  return touching < 4;
}

double unbalanced_force_ratio(const Model& model, const State& s) {
  const std::size_t n = model.n_particles;
  // Mean |resultant| over particles (serial sums: deterministic)
  double sum_res = 0.0;
  for (std::size_t p = 0; p < n; ++p) sum_res += s.force[p].norm();
  return force_ratio(sum_res / static_cast<double>(n), mean_contact_force(s));
}

double max_unbalanced_force_ratio(const Model& model, const State& s) {
  double max_res = 0.0;
  for (std::size_t p = 0; p < model.n_particles; ++p) max_res = std::max(max_res, s.force[p].norm());
  return force_ratio(max_res, mean_contact_force(s));
}

Energies energies(const Model& model, const State& s) {
  // At the time t of the last force evaluation. Kinetic energy as ½ m v(t − dt/2)·v(t + dt/2),
  // with v(t − dt/2) = v(t + dt/2) − a(t) dt (undamped): the leapfrog energy that is exactly
  // conserved for linear forces, where ½ m v(t)² would oscillate by O((ω dt)²). Elastic
  // energies from the contact forces of that evaluation.
  Energies e;
  const double dt = s.dt_s;
  for (std::size_t p = 0; p < model.n_particles; ++p) {
    const Vec3& v = s.velocity[p];
    const Vec3& w = s.angular_velocity[p];
    e.kinetic_translational += 0.5 * model.mass[p] * v.dot(v - dt * model.inv_mass[p] * s.force[p]);
    e.kinetic_rotational += 0.5 * model.inertia[p] * w.dot(w - dt * model.inv_inertia[p] * s.torque[p]);
  }
  const Contacts& c = s.contacts;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (!(c.flags[k] & kTouching)) continue;
    // (a plastic unbonded contact gives back only what its unloading line λ kn holds)
    const double kn = detail::unloading_normal_stiffness(model, c, k);
    if (kn > 0.0) e.elastic_normal += 0.5 * c.normal_force[k] * c.normal_force[k] / kn;
    if (c.ks[k] > 0.0) e.elastic_shear += 0.5 * c.shear_force[k].squaredNorm() / c.ks[k];
  }
  for (const Wall& w : s.walls) e.elastic_normal += w.elastic_energy_J;
  return e;
}

std::uint64_t state_hash(const State& s) {
  Hasher h;
  const auto vecs = [&](const std::vector<Vec3>& v) { h.bytes(v.data(), v.size() * sizeof(Vec3)); };
  vecs(s.position);
  vecs(s.velocity);
  vecs(s.angular_velocity);
  h.add(std::span<const std::uint8_t>(s.bond_broken));
  h.add(std::span<const double>(s.bond_rest_penetration));
  const Contacts& c = s.contacts;
  h.add(std::span<const std::int32_t>(c.i));
  h.add(std::span<const std::int32_t>(c.j));
  h.add(std::span<const std::uint8_t>(c.flags));
  h.add(std::span<const double>(c.rest_penetration));
  // (the plastic state only where it exists: hashes of the elastic law are unchanged)
  if (std::any_of(c.plastic_penetration.begin(), c.plastic_penetration.end(), [](double d) { return d != 0.0; }))
    h.add(std::span<const double>(c.plastic_penetration));
  vecs(c.shear_force);
  for (const Wall& w : s.walls) {
    h.value(static_cast<std::uint8_t>(w.mode));
    h.value(w.position_m);
    h.value(w.velocity_m_s);
    h.value(w.target_stress_Pa);
  }
  h.value(s.time_s);
  h.value(s.step);
  h.value(s.dt_s);
  h.value(s.stage);
  h.value(static_cast<std::uint64_t>(s.cracks.size()));
  for (const CrackRecord& cr : s.cracks) {
    h.value(cr.step);
    h.value(cr.i);
    h.value(cr.j);
    h.value(static_cast<std::uint8_t>(cr.mode));
    h.bytes(cr.point.data(), 3 * sizeof(double));
  }
  return h.digest();
}

std::size_t n_intact_bonds(const State& s) {
  return static_cast<std::size_t>(std::count(s.bond_broken.begin(), s.bond_broken.end(), std::uint8_t{0}));
}

}  // namespace drilos::core
