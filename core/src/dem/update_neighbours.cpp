// Stage 1 of a step: the Verlet neighbour list.
//
// The list holds every pair (i < j) closer than R_i + R_j + skin at the last rebuild, every
// intact bond and every broken bond whose spheres have not separated yet. It is rebuilt
// only when the two largest displacements since the last rebuild add up to more than the
// skin (detail::LargestTwo), so no contact can appear between two rebuilds outside the
// list. Rebuilding carries the contact history (shear force, flags, rest state) over by
// (i, j): both lists are sorted by (i, j).
#include <algorithm>
#include <cmath>

#include "dem/dem_internal.hpp"

namespace drilos::core {
namespace detail {

void finish_contacts(const Model& model, Contacts& c) {
  const std::size_t n = model.n_particles;
  const std::size_t m = c.i.size();
  // Stiffness from the materials and radii: kn = 2E1R1E2R2/(E1R1+E2R2), ks the same with α·E
  c.kn.resize(m);
  c.ks.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    const auto i = static_cast<std::size_t>(c.i[k]), j = static_cast<std::size_t>(c.j[k]);
    const MaterialParams& mi = model.materials[static_cast<std::size_t>(model.material[i])];
    const MaterialParams& mj = model.materials[static_cast<std::size_t>(model.material[j])];
    const double ei = mi.young_Pa * model.radius[i], ej = mj.young_Pa * model.radius[j];
    c.kn[k] = pair_stiffness(ei, ej);
    c.ks[k] = pair_stiffness(ei * mi.stiffness_ratio, ej * mj.stiffness_ratio);
  }
  // Outputs of contact_forces()
  c.normal_force.resize(m, 0.0);
  c.force.resize(m, Vec3::Zero());
  c.torque_j.resize(m, Vec3::Zero());
  c.torque_i.resize(m, Vec3::Zero());
  // CSR by i
  c.offset.assign(n + 1, 0);
  for (std::size_t k = 0; k < m; ++k) ++c.offset[static_cast<std::size_t>(c.i[k]) + 1];
  for (std::size_t p = 0; p < n; ++p) c.offset[p + 1] += c.offset[p];
  // Transpose by j, contacts of each j in ascending contact index
  c.by_j_offset.assign(n + 1, 0);
  for (std::size_t k = 0; k < m; ++k) ++c.by_j_offset[static_cast<std::size_t>(c.j[k]) + 1];
  for (std::size_t p = 0; p < n; ++p) c.by_j_offset[p + 1] += c.by_j_offset[p];
  c.by_j_contact.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    const auto j = static_cast<std::size_t>(c.j[k]);
    c.by_j_contact[static_cast<std::size_t>(c.by_j_offset[j])] = static_cast<std::int32_t>(k);
    ++c.by_j_offset[j];  // running cursor, shifted back below
  }
  for (std::size_t p = n; p > 0; --p) c.by_j_offset[p] = c.by_j_offset[p - 1];
  c.by_j_offset[0] = 0;
}

namespace {

void rebuild(const Model& model, State& s) {
  const std::size_t n = model.n_particles;
  const int nt = thread_count(model);
  const double skin = model.verlet_skin;
  const std::vector<Vec3>& x = s.position;
  const std::vector<double>& r = model.radius;
  build_grid(x, 2.0 * model.max_radius + skin, s.grid);
  const CellGrid& grid = s.grid;

  // The previous list becomes contacts_back; it is empty before the first build
  std::swap(s.contacts, s.contacts_back);
  const Contacts& old = s.contacts_back;
  const bool have_old = old.offset.size() == n + 1;
  Contacts& c = s.contacts;

  // Pass 1: an upper bound of the pairs of each i (the particles of its 27 cells, counted
  // without a distance: pass 2 then searches once; + bonds + broken-bond contacts)
  std::vector<std::int32_t>& bound = c.by_j_offset;  // reused as scratch until finish_contacts
  bound.assign(n + 1, 0);
#pragma omp parallel for num_threads(nt) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    std::int32_t count = count_near(grid, x[i]);
    count += model.bond_offset[i + 1] - model.bond_offset[i];
    if (have_old)
      for (std::int32_t k = old.offset[i]; k < old.offset[i + 1]; ++k)
        if (old.flags[static_cast<std::size_t>(k)] & kBrokenBond) ++count;
    bound[i + 1] = count;
  }
  for (std::size_t p = 0; p < n; ++p) bound[p + 1] += bound[p];

  // Pass 2: the candidate j of each i, sorted and unique
  std::vector<std::int32_t>& cand = s.scratch_int;
  cand.resize(static_cast<std::size_t>(bound[n]) + 1);
  std::vector<std::int32_t>& count = c.offset;  // final count of pairs per i, at [i + 1]
  count.assign(n + 1, 0);
#pragma omp parallel for num_threads(nt) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    std::int32_t* seg = cand.data() + bound[i];
    std::int32_t len = 0;
    const Vec3 xi = x[i];
    const double ri = r[i] + skin;
    for_each_near(grid, xi, [&](std::int32_t j) {
      if (static_cast<std::size_t>(j) <= i) return;
      const double reach = ri + r[static_cast<std::size_t>(j)];
      if ((x[static_cast<std::size_t>(j)] - xi).squaredNorm() < reach * reach) seg[len++] = j;
    });
    for (std::int32_t b = model.bond_offset[i]; b < model.bond_offset[i + 1]; ++b)
      if (!s.bond_broken[static_cast<std::size_t>(b)]) seg[len++] = model.bond_j[static_cast<std::size_t>(b)];
    if (have_old)
      for (std::int32_t k = old.offset[i]; k < old.offset[i + 1]; ++k)
        if (old.flags[static_cast<std::size_t>(k)] & kBrokenBond) seg[len++] = old.j[static_cast<std::size_t>(k)];
    std::sort(seg, seg + len);
    count[i + 1] = static_cast<std::int32_t>(std::unique(seg, seg + len) - seg);
  }
  for (std::size_t p = 0; p < n; ++p) count[p + 1] += count[p];
  const auto m = static_cast<std::size_t>(count[n]);

  // Pass 3: the new list, history carried over from the old one by (i, j)
  c.i.resize(m);
  c.j.resize(m);
  c.bond.resize(m);
  c.flags.resize(m);
  c.shear_force.resize(m);
  c.rest_penetration.resize(m);
  const bool plastic = old.plastic_penetration.size() == old.size() && have_old;
  c.plastic_penetration.assign(m, 0.0);
#pragma omp parallel for num_threads(nt) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t* seg = cand.data() + bound[i];
    const std::int32_t len = count[i + 1] - count[i];
    std::int32_t ko = have_old ? old.offset[i] : 0;
    const std::int32_t ko_end = have_old ? old.offset[i + 1] : 0;
    std::int32_t b = model.bond_offset[i];
    const std::int32_t b_end = model.bond_offset[i + 1];
    for (std::int32_t q = 0; q < len; ++q) {
      const std::int32_t j = seg[q];
      const auto k = static_cast<std::size_t>(count[i] + q);
      c.i[k] = static_cast<std::int32_t>(i);
      c.j[k] = j;
      while (ko < ko_end && old.j[static_cast<std::size_t>(ko)] < j) ++ko;
      if (ko < ko_end && old.j[static_cast<std::size_t>(ko)] == j) {
        // A known pair: keep its history
        const auto o = static_cast<std::size_t>(ko);
        c.bond[k] = old.bond[o];
        c.flags[k] = old.flags[o];
        c.shear_force[k] = old.shear_force[o];
        c.rest_penetration[k] = old.rest_penetration[o];
        if (plastic) c.plastic_penetration[k] = old.plastic_penetration[o];
        continue;
      }
      // A new pair: look its bond up (bonds of i are sorted by j)
      while (b < b_end && model.bond_j[static_cast<std::size_t>(b)] < j) ++b;
      const bool has_bond = b < b_end && model.bond_j[static_cast<std::size_t>(b)] == j;
      const bool intact = has_bond && !s.bond_broken[static_cast<std::size_t>(b)];
      c.bond[k] = has_bond ? b : -1;
      c.flags[k] = intact ? kBonded : 0;
      c.shear_force[k] = Vec3::Zero();
      c.rest_penetration[k] = intact ? s.bond_rest_penetration[static_cast<std::size_t>(b)] : 0.0;
    }
  }
  finish_contacts(model, c);

  // Reference positions for the displacement criterion; the time step follows the contacts
  s.reference_position = s.position;
  s.neighbours_valid = true;
  ++s.n_neighbour_rebuilds;
  s.dt_s = model.settings.fixed_dt_s > 0.0 ? model.settings.fixed_dt_s
                                           : model.settings.dt_safety * critical_time_step(model, s);
}

}  // namespace
}  // namespace detail

void update_neighbours(const Model& model, State& s, bool force_rebuild) {
  if (!force_rebuild && s.neighbours_valid) {
    // Rebuild only when the two largest displacements since the last rebuild exceed the skin
    detail::LargestTwo top;
    for (std::size_t p = 0; p < model.n_particles; ++p)
      top.add((s.position[p] - s.reference_position[p]).squaredNorm());
    if (!top.outdated(model.verlet_skin)) return;
  }
  detail::rebuild(model, s);
}

}  // namespace drilos::core
