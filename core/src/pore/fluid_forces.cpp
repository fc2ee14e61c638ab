// Fluid forces on the spheres from the pore pressures and the menisci (seed Eq. 2–6,
// Yuan & Chareyre 2017), and the throat size classes of the seed's Fig. 6.
//
// Pressure: the part of sphere k inside pore p is bounded by its spherical surface and by
// the flat sectors it cuts in the pore's facets. A closed surface has ∮ n dA = 0, so the
// pressure P over the spherical part pushes with P Σ_facets S_k n_out (sector area S_k,
// outward facet normal n_out): the precomputed pore_force_factor. Uniform pressure cancels
// exactly across each facet, the check of a saturated packing.
// Menisci: on an air–water throat the interface carries pc × A_f towards the water; surface
// tension along the contact lines passes it on to the spheres in proportion to their
// contact-line length (YADE's A_f θk rk / Σ θ r).
#include <string>

#include "drilos/base/error.hpp"
#include "drilos/core/pore_network.hpp"

namespace drilos::core {

void pressure_forces(const PoreNetwork& network, const std::vector<double>& pore_pressure,
                     std::vector<Vec3>& force_out, std::array<Vec3, 6>* wall_force_out) {
  const std::int32_t n_pores = network.n_pores();
  if (static_cast<std::int32_t>(pore_pressure.size()) != n_pores)
    fail("", "pressure_forces", std::to_string(pore_pressure.size()) + " pore pressures",
         std::to_string(n_pores) + " (one per pore)");
  if (network.pore_force_factor.size() != static_cast<std::size_t>(n_pores))
    fail("", "pressure_forces", "a network built without force factors", "compute_force_factors = true");
  force_out.assign(static_cast<std::size_t>(network.n_particles), Vec3::Zero());
  if (wall_force_out) wall_force_out->fill(Vec3::Zero());
  // Serial sum in pore order: the result does not depend on the thread count
  for (std::int32_t p = 0; p < n_pores; ++p) {
    const double P = pore_pressure[p];
    if (P == 0.0) continue;
    const auto& ids = network.pore_vertex[p];
    for (int s = 0; s < 4; ++s) {
      if (is_face_vertex(ids[s])) {
        // Wall pushed outwards by the pressure on its wetted area
        if (wall_force_out) {
          const int f = face_of_vertex(ids[s]);
          (*wall_force_out)[f] += P * network.pore_wall_area[p][s] * face_outward_normal(f);
        }
        continue;
      }
      force_out[ids[s]] += P * network.pore_force_factor[p][s];
    }
  }
}

void meniscus_forces(const PoreNetwork& network, const std::vector<double>& capillary_pressure,
                     std::vector<Vec3>& force_out) {
  const std::int32_t n_throats = network.n_throats();
  if (static_cast<std::int32_t>(capillary_pressure.size()) != n_throats)
    fail("", "meniscus_forces", std::to_string(capillary_pressure.size()) + " throat pressures",
         std::to_string(n_throats) + " (one per throat)");
  if (force_out.size() != static_cast<std::size_t>(network.n_particles))
    fail("", "meniscus_forces", std::to_string(force_out.size()) + " forces",
         std::to_string(network.n_particles) + " (one per particle)");
  if (network.throat_meniscus_area.size() != static_cast<std::size_t>(n_throats))
    fail("", "meniscus_forces", "a network built without force factors", "compute_force_factors = true");
  for (std::int32_t t = 0; t < n_throats; ++t) {
    const double pc = capillary_pressure[t];
    if (pc == 0.0) continue;
    // seed Eq. 3: F = A_eff (p_n − p_w) n, shared by contact-line length (Eq. 4, θ = 0)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t i = network.throat_vertex[t][k];
      if (is_face_vertex(i)) continue;
      force_out[i] += pc * network.throat_meniscus_area[t][k] * network.throat_normal[t];
    }
  }
}

ThroatRadiusClasses throat_radius_classes(const PoreNetwork& network, const std::vector<double>& radii,
                                          bool interior_only) {
  if (radii.size() != static_cast<std::size_t>(network.n_throats()))
    fail("", "throat_radius_classes", std::to_string(radii.size()) + " radii",
         std::to_string(network.n_throats()) + " (one per throat)");
  ThroatRadiusClasses c;
  for (std::int32_t t = 0; t < network.n_throats(); ++t) {
    const double r = radii[t];
    if (!(r > 0.0)) continue;
    if (interior_only) {
      const auto& v = network.throat_vertex[t];
      if (is_face_vertex(v[0]) || is_face_vertex(v[1]) || is_face_vertex(v[2])) continue;
    }
    int k = 3;
    if (r > ThroatRadiusClasses::kBounds[0]) k = 0;
    else if (r > ThroatRadiusClasses::kBounds[1]) k = 1;
    else if (r > ThroatRadiusClasses::kBounds[2]) k = 2;
    ++c.count[k];
    ++c.total;
  }
  for (int k = 0; k < 4; ++k)
    c.fraction[k] = c.total > 0 ? static_cast<double>(c.count[k]) / static_cast<double>(c.total) : 0.0;
  return c;
}

}  // namespace drilos::core
