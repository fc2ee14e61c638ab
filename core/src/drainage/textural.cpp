// Sub-resolution (textural) pores inside the aggregates and the coating: the invasion radii of
// the elements inside one aggregate scaled to the real primaries (drainage.hpp, TexturalPores;
// docs/physics.md § 4, textural pores).
#include <algorithm>
#include <cmath>
#include <string>

#include "drilos/base/error.hpp"
#include "drilos/core/drainage.hpp"

namespace drilos::core {

TexturalGroups textural_groups(const Packing& packing, const TexturalPores& settings) {
  TexturalGroups g;
  if (!settings.enabled) return g;
  const auto check = [](const char* key, double d) {
    if (!(d > 0.0) || !std::isfinite(d))
      fail("textural pores", key, std::to_string(d), "a primary diameter > 0 m");
  };
  check("textural_coarse_diameter", settings.coarse_diameter_m);
  check("textural_fine_diameter", settings.fine_diameter_m);
  check("textural_coating_diameter", settings.coating_diameter_m);
  const auto n = packing.size();
  const auto coating_group = static_cast<std::int32_t>(packing.aggregate_class.size());
  g.group.assign(n, -1);
  g.scale.assign(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    double d = 0.0;
    if (packing.material[i] == kCoating) {
      g.group[i] = coating_group;
      d = settings.coating_diameter_m;
    } else if (const std::int32_t a = packing.aggregate[i]; a >= 0) {
      if (static_cast<std::size_t>(a) >= packing.aggregate_class.size())
        fail("packing", "aggregate", "particle " + std::to_string(i) + " in aggregate " + std::to_string(a),
             "an aggregate id below " + std::to_string(packing.aggregate_class.size()));
      const std::int32_t k = packing.aggregate_class[static_cast<std::size_t>(a)];
      if (k != 0 && k != 1)
        fail("packing", "aggregate_class", "aggregate " + std::to_string(a) + " of class " + std::to_string(k),
             "0 (coarse) or 1 (fine)");
      g.group[i] = a;
      d = k == 0 ? settings.coarse_diameter_m : settings.fine_diameter_m;
    } else {
      continue;
    }
    g.scale[i] = std::min(1.0, d / (2.0 * packing.radius[i]));
  }
  return g;
}

TexturalCount apply_textural_pores(PoreNetwork& net, const TexturalGroups& g) {
  TexturalCount count;
  if (g.empty()) return count;
  if (!net.has_throat_radii || !net.has_pore_sizes)
    fail("", "apply_textural_pores", "a network without throat radii or pore sizes",
         "a full build (compute_throat_radii and compute_pore_sizes)");
  if (g.group.size() != static_cast<std::size_t>(net.n_particles))
    fail("", "apply_textural_pores", std::to_string(g.group.size()) + " particles",
         std::to_string(net.n_particles) + " (the network's)");
  // Group shared by all vertices (-1 if a face vertex, a loose grain or two groups); the
  // scale is the vertices' mean ratio (one ratio per group for monodisperse primaries)
  const auto shared = [&](const auto& ids, double& scale) {
    std::int32_t grp = -2;
    double sum = 0.0;
    for (const std::int32_t v : ids) {
      if (is_face_vertex(v)) return false;
      const std::int32_t gv = g.group[static_cast<std::size_t>(v)];
      if (gv < 0 || (grp != -2 && gv != grp)) return false;
      grp = gv;
      sum += g.scale[static_cast<std::size_t>(v)];
    }
    scale = sum / static_cast<double>(ids.size());
    return true;
  };
  double scale = 1.0;
  for (std::size_t t = 0; t < net.throat_vertex.size(); ++t)
    if (shared(net.throat_vertex[t], scale)) {
      net.throat_entry_radius[t] *= scale;
      ++count.throats;
    }
  for (std::size_t p = 0; p < net.pore_vertex.size(); ++p)
    if (shared(net.pore_vertex[p], scale)) {
      net.pore_radius[p] *= scale;
      ++count.pores;
    }
  return count;
}

}  // namespace drilos::core
