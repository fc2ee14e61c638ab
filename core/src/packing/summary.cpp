// Packing counts and porosities (docs/physics.md §1: porosity = 1 - Σ V_sphere / V_box).
#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>
#include <set>
#include <vector>
#include <sstream>

#include "drilos/core/packing.hpp"
#include "pairs.hpp"

namespace drilos::core {
namespace {

// 16-point Gauss-Legendre nodes and weights on [-1, 1]
constexpr std::array<double, 8> kNode = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274,
                                         0.6178762444026438, 0.7554044083550030, 0.8656312023878318,
                                         0.9445750230732326, 0.9894009349916499};
constexpr std::array<double, 8> kWeight = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025,
                                           0.1495959888165767, 0.1246289712555339, 0.0951585116824928,
                                           0.0622535239386479, 0.0271524594117541};
constexpr int kPanels = 2;  // panels per piece

// ∫ f(u) du over [a, b] ⊂ [c − R, c + R], with u = c + R sin θ (removes the square-root
// behaviour at u = c ± R), Gauss-Legendre on pieces split at the kinks in `breaks`
template <class F>
double integrate(double c, double radius, double a, double b, std::vector<double> breaks, F&& f) {
  if (!(b > a)) return 0.0;
  auto angle = [&](double u) { return std::asin(std::clamp((u - c) / radius, -1.0, 1.0)); };
  std::vector<double> t{angle(a), angle(b)};
  for (double u : breaks)
    if (u > a && u < b) t.push_back(angle(u));
  std::sort(t.begin(), t.end());
  double sum = 0.0;
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    const double h = (t[k + 1] - t[k]) / kPanels;
    for (int p = 0; p < kPanels; ++p) {
      const double mid = t[k] + (p + 0.5) * h, half = 0.5 * h;
      for (std::size_t q = 0; q < kNode.size(); ++q)
        for (double th : {mid - half * kNode[q], mid + half * kNode[q]})
          sum += kWeight[q] * half * radius * std::cos(th) * f(c + radius * std::sin(th));
    }
  }
  return sum;
}

// Coordinates c ± sqrt(r² − d²) where a circle of radius r about c meets a line at distance d
void add_crossings(std::vector<double>& out, double c, double r2, double d) {
  if (d * d < r2) {
    out.push_back(c - std::sqrt(r2 - d * d));
    out.push_back(c + std::sqrt(r2 - d * d));
  }
}

}  // namespace

double sphere_box_volume(const Vec3& c, double r, const Vec3& lo, const Vec3& hi) {
  // Wholly inside or wholly outside: exact
  if (((c.array() - r) >= lo.array()).all() && ((c.array() + r) <= hi.array()).all())
    return 4.0 / 3.0 * std::numbers::pi * r * r * r;
  if (((c.array() + r) <= lo.array()).any() || ((c.array() - r) >= hi.array()).any()) return 0.0;
  // Cut: ∫ dz ∫ dx (clipped chord length in y) over the disc sections, split where the
  // section circle meets a face line or a corner (kinks of the integrand)
  std::vector<double> zb;
  for (double dx : {c[0] - lo[0], hi[0] - c[0]})
    for (double dy : {c[1] - lo[1], hi[1] - c[1]}) {
      add_crossings(zb, c[2], r * r, dx);
      add_crossings(zb, c[2], r * r, dy);
      add_crossings(zb, c[2], r * r, std::hypot(dx, dy));
    }
  return integrate(c[2], r, std::max(lo[2], c[2] - r), std::min(hi[2], c[2] + r), zb, [&](double z) {
    const double rho2 = r * r - (z - c[2]) * (z - c[2]);
    if (rho2 <= 0.0) return 0.0;
    const double rho = std::sqrt(rho2);
    std::vector<double> xb;
    add_crossings(xb, c[0], rho2, c[1] - lo[1]);
    add_crossings(xb, c[0], rho2, hi[1] - c[1]);
    return integrate(c[0], rho, std::max(lo[0], c[0] - rho), std::min(hi[0], c[0] + rho), xb, [&](double x) {
      const double h2 = rho2 - (x - c[0]) * (x - c[0]);
      if (h2 <= 0.0) return 0.0;
      const double h = std::sqrt(h2);
      return std::max(0.0, std::min(hi[1], c[1] + h) - std::max(lo[1], c[1] - h));
    });
  });
}

PackingSummary summarize(const Packing& p) {
  PackingSummary s;
  s.n_particles = p.size();
  s.box_size = p.box_hi - p.box_lo;
  // Interface: top of the highest coating sphere (within the box)
  s.coating_top = p.box_lo[2];
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.material[i] == kCoating) {
      ++s.n_particles_coating;
      s.coating_top = std::max(s.coating_top, p.position[i][2] + p.radius[i]);
    } else {
      ++s.n_particles_matrix;
    }
  }
  s.coating_top = std::min(s.coating_top, p.box_hi[2]);
  std::vector<char> bonded(p.size(), 0);
  for (const auto& b : p.bonds) bonded[static_cast<std::size_t>(b.i)] = bonded[static_cast<std::size_t>(b.j)] = 1;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!bonded[i]) ++(p.material[i] == kCoating ? s.n_unbonded_coating : s.n_unbonded_matrix);
  for (const auto& b : p.bonds) {
    const int mi = p.material[static_cast<std::size_t>(b.i)], mj = p.material[static_cast<std::size_t>(b.j)];
    if (mi != mj) ++s.n_bonds_across;
    else if (mi == kCoating) ++s.n_bonds_coating;
    else ++s.n_bonds_matrix;
  }
  // Aggregates present, by class
  std::set<std::int32_t> present;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.aggregate[i] >= 0) present.insert(p.aggregate[i]);
  for (std::int32_t a : present) {
    const auto k = static_cast<std::size_t>(a);
    if (k < p.aggregate_class.size() && p.aggregate_class[k] == 1) ++s.n_aggregates_fine;
    else ++s.n_aggregates_coarse;
  }
  // Porosity of each region from the clipped sphere volumes
  const Vec3 mlo(p.box_lo[0], p.box_lo[1], s.coating_top);
  const Vec3 chi(p.box_hi[0], p.box_hi[1], s.coating_top);
  double v_matrix = 0.0, v_coating = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    v_matrix += sphere_box_volume(p.position[i], p.radius[i], mlo, p.box_hi);
    if (s.n_particles_coating > 0) v_coating += sphere_box_volume(p.position[i], p.radius[i], p.box_lo, chi);
  }
  const double area = s.box_size[0] * s.box_size[1];
  s.porosity_matrix = 1.0 - v_matrix / (area * (p.box_hi[2] - s.coating_top));
  s.porosity_coating = s.n_particles_coating > 0 ? 1.0 - v_coating / (area * (s.coating_top - p.box_lo[2]))
                                                 : std::numeric_limits<double>::quiet_NaN();
  // Largest overlap of a touching pair that carries no bond (its force is not at rest)
  std::set<std::pair<std::int32_t, std::int32_t>> bond_set;
  for (const auto& b : p.bonds) bond_set.insert({b.i, b.j});
  detail::for_each_near_pair(p.position, p.radius, 0.0, [&](std::size_t i, std::size_t j) {
    if (bond_set.count({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j)})) return;
    const double delta = p.radius[i] + p.radius[j] - (p.position[i] - p.position[j]).norm();
    s.max_unbonded_overlap = std::max(s.max_unbonded_overlap, delta / std::min(p.radius[i], p.radius[j]));
  });
  s.mean_bonds_per_particle = s.n_particles > 0 ? 2.0 * static_cast<double>(p.bonds.size()) / static_cast<double>(s.n_particles) : 0.0;
  return s;
}

std::string format_summary(const PackingSummary& s) {
  std::ostringstream o;
  o << std::setprecision(4);
  o << "  box                 " << s.box_size[0] * 1e3 << " x " << s.box_size[1] * 1e3 << " x "
    << s.box_size[2] * 1e3 << " mm\n";
  o << "  particles           " << s.n_particles << " (matrix " << s.n_particles_matrix << ", coating "
    << s.n_particles_coating << ")\n";
  o << "  bonds               matrix " << s.n_bonds_matrix << ", coating " << s.n_bonds_coating
    << ", across " << s.n_bonds_across << " (" << s.mean_bonds_per_particle << " per particle; unbonded: matrix "
    << s.n_unbonded_matrix << ", coating " << s.n_unbonded_coating << ")\n";
  o << "  unbonded overlap    " << s.max_unbonded_overlap << " x smaller radius (largest)\n";
  o << "  aggregates          coarse " << s.n_aggregates_coarse << ", fine " << s.n_aggregates_fine << "\n";
  o << "  porosity            matrix " << s.porosity_matrix;
  if (s.n_particles_coating > 0)
    o << ", coating " << s.porosity_coating << " (z < " << s.coating_top * 1e3 << " mm)";
  o << "\n";
  return o.str();
}

}  // namespace drilos::core
