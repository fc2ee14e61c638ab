// Observables of the sample as a solid: the laser-line height of the top surface
// (PHYSICS §6, paper §2.5) and the porosity of a box with the spheres clipped at its faces.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "drilos/base/error.hpp"
#include "drilos/core/observables.hpp"

namespace drilos::core {

namespace {
constexpr double kPi = std::numbers::pi;
}

// ---------------------------------------------------------------------------------------
// Whole-surface grid
// ---------------------------------------------------------------------------------------
void surface_grid(std::span<const Vec3> position, std::span<const double> radius,
                  std::span<const std::uint8_t> mask, const Vec3& box_lo, const Vec3& box_hi,
                  const SurfaceGridSettings& s, SurfaceGrid& grid) {
  require(position.size() == radius.size() && (mask.empty() || mask.size() == radius.size()),
          "surface_grid: found " + std::to_string(position.size()) + " positions, " +
              std::to_string(radius.size()) + " radii and a mask of " + std::to_string(mask.size()) +
              ", expected equal sizes (or an empty mask)");
  require(s.n >= 1, "surface_grid: n = " + std::to_string(s.n) + ", expected >= 1");
  require(s.fraction > 0.0 && s.fraction <= 1.0,
          "surface_grid: fraction = " + std::to_string(s.fraction) + ", expected in (0, 1]");
  const int n = s.n;
  // Grid cells over the central fraction of the face
  std::array<double, 2> lo{}, step{};
  for (int a = 0; a < 2; ++a) {
    const double width = box_hi[a] - box_lo[a];
    require(width > 0.0, "surface_grid: an empty box, expected box_hi > box_lo");
    lo[static_cast<std::size_t>(a)] = box_lo[a] + 0.5 * (1.0 - s.fraction) * width;
    step[static_cast<std::size_t>(a)] = s.fraction * width / n;
  }
  const double floor = box_lo.z();
  grid.height.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(n),
                     -std::numeric_limits<double>::infinity());
  // Each grain raises the rays under its disc
  for (std::size_t k = 0; k < radius.size(); ++k) {
    if (!mask.empty() && !mask[k]) continue;
    const Vec3& c = position[k];
    const double r = radius[k];
    std::array<int, 2> i0{}, i1{};
    for (int a = 0; a < 2; ++a) {
      const auto ua = static_cast<std::size_t>(a);
      i0[ua] = std::max(0, static_cast<int>(std::ceil((c[a] - r - lo[ua]) / step[ua] - 0.5)));
      i1[ua] = std::min(n - 1, static_cast<int>(std::floor((c[a] + r - lo[ua]) / step[ua] - 0.5)));
    }
    for (int iy = i0[1]; iy <= i1[1]; ++iy) {
      const double dy = lo[1] + (iy + 0.5) * step[1] - c.y();
      for (int ix = i0[0]; ix <= i1[0]; ++ix) {
        const double dx = lo[0] + (ix + 0.5) * step[0] - c.x();
        const double q = r * r - dx * dx - dy * dy;
        if (q < 0.0) continue;
        double& h = grid.height[static_cast<std::size_t>(iy) * static_cast<std::size_t>(n) +
                                static_cast<std::size_t>(ix)];
        h = std::max(h, c.z() + std::sqrt(q));
      }
    }
  }
  // Mean over every ray; a ray through a hole reads the floor
  double sum = 0.0;
  grid.n_hits = 0;
  for (double& h : grid.height) {
    if (std::isfinite(h)) ++grid.n_hits;
    else h = floor;
    sum += h;
  }
  grid.mean_height = sum / static_cast<double>(grid.height.size());
}

// ---------------------------------------------------------------------------------------
// Layers of a coated sample
// ---------------------------------------------------------------------------------------
namespace {
// Mean centre height of the grains with material `m` (and, if given, mask 1) [m]; NaN if none.
double mean_centre_height(std::span<const Vec3> position, std::span<const std::int32_t> material,
                          std::int32_t m, std::span<const std::uint8_t> mask) {
  double sum = 0.0;
  std::int64_t n = 0;
  for (std::size_t k = 0; k < position.size(); ++k) {
    if (material[k] != m || (!mask.empty() && !mask[k])) continue;
    sum += position[k].z();
    ++n;
  }
  return n ? sum / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
}
constexpr std::int32_t kMatrixId = 0, kCoatingId = 1;
}  // namespace

LayerHeights layer_heights(std::span<const Vec3> position, std::span<const std::int32_t> material,
                           std::span<const std::uint8_t> interface, double floor_z, double top) {
  require(material.size() == position.size() && interface.size() == position.size(),
          "layer_heights: found " + std::to_string(position.size()) + " positions, " +
              std::to_string(material.size()) + " materials and " + std::to_string(interface.size()) +
              " interface flags, expected equal sizes");
  LayerHeights h;
  const double slab_top = floor_z + 2.0 * (mean_centre_height(position, material, kCoatingId, {}) - floor_z);
  const double z_interface = mean_centre_height(position, material, kMatrixId, interface);
  h.slab = slab_top - floor_z;
  h.interface = z_interface - slab_top;
  h.matrix = top - z_interface;
  return h;
}

std::vector<std::uint8_t> interface_layer(std::span<const Vec3> position, std::span<const double> radius,
                                          std::span<const std::int32_t> material, double floor_z) {
  require(material.size() == position.size() && radius.size() == position.size(),
          "interface_layer: found " + std::to_string(position.size()) + " positions, " +
              std::to_string(radius.size()) + " radii and " + std::to_string(material.size()) +
              " materials, expected equal sizes");
  const double zc = mean_centre_height(position, material, kCoatingId, {});
  if (!std::isfinite(zc)) return {};
  const double slab_top = floor_z + 2.0 * (zc - floor_z);
  double d_max = 0.0;
  for (std::size_t k = 0; k < radius.size(); ++k)
    if (material[k] == kMatrixId) d_max = std::max(d_max, 2.0 * radius[k]);
  std::vector<std::uint8_t> out(position.size(), 0);
  for (std::size_t k = 0; k < position.size(); ++k)
    out[k] = material[k] == kMatrixId && position[k].z() - radius[k] < slab_top + d_max ? 1 : 0;
  return out;
}

// ---------------------------------------------------------------------------------------
// Laser line
// ---------------------------------------------------------------------------------------
void laser_line(std::span<const Vec3> position, std::span<const double> radius,
                const Vec3& box_lo, const Vec3& box_hi, const LaserLineSettings& s,
                LaserLine& line) {
  // Validate the settings and the inputs
  require(position.size() == radius.size(),
          "laser_line: found " + std::to_string(position.size()) + " positions and " +
              std::to_string(radius.size()) + " radii, expected equal sizes");
  require(s.n_points >= 1, "laser_line: n_points = " + std::to_string(s.n_points) +
                               ", expected >= 1");
  require(s.axis == 0 || s.axis == 1,
          "laser_line: axis = " + std::to_string(s.axis) + ", expected 0 (x) or 1 (y)");
  const int a = s.axis, b = 1 - s.axis;
  const double lo = box_lo[a] + s.margin, hi = box_hi[a] - s.margin;
  require(hi > lo, "laser_line: margin " + std::to_string(s.margin) +
                       " m leaves no line inside the box, expected < half the box width");
  const double y0 = std::isnan(s.offset) ? 0.5 * (box_lo[b] + box_hi[b]) : s.offset;
  const int n = s.n_points;
  const double dx = (hi - lo) / n;

  // Points at the centres of n equal segments of the line
  line.coord.resize(static_cast<std::size_t>(n));
  line.height.assign(static_cast<std::size_t>(n), -std::numeric_limits<double>::infinity());
  for (int i = 0; i < n; ++i) line.coord[static_cast<std::size_t>(i)] = lo + (i + 0.5) * dx;

  // Each sphere the line crosses raises the points under its cap: z + √(r² − dx² − dy²)
  for (std::size_t k = 0; k < radius.size(); ++k) {
    const Vec3& c = position[k];
    const double r = radius[k];
    const double dy = c[b] - y0;
    const double rr = r * r - dy * dy;
    if (rr <= 0.0) continue;
    const double half = std::sqrt(rr);
    const int i0 = std::max(0, static_cast<int>(std::ceil((c[a] - half - lo) / dx - 0.5)));
    const int i1 = std::min(n - 1, static_cast<int>(std::floor((c[a] + half - lo) / dx - 0.5)));
    for (int i = i0; i <= i1; ++i) {
      const double d = line.coord[static_cast<std::size_t>(i)] - c[a];
      const double q = rr - d * d;
      if (q < 0.0) continue;
      double& h = line.height[static_cast<std::size_t>(i)];
      h = std::max(h, c.z() + std::sqrt(q));
    }
  }

  // Mean over the points that hit a sphere (or that see the floor, if configured)
  double sum = 0.0;
  int n_count = 0;
  line.n_hits = 0;
  for (double& h : line.height) {
    if (std::isfinite(h)) {
      ++line.n_hits;
      sum += h;
      ++n_count;
    } else {
      h = std::numeric_limits<double>::quiet_NaN();
      if (s.misses_see_floor) {
        sum += box_lo.z();
        ++n_count;
      }
    }
  }
  if (s.allow_empty && line.n_hits == 0) {
    line.mean_height = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  require(line.n_hits > 0, "laser_line: no point of the line hits a sphere (" +
                               std::to_string(radius.size()) +
                               " spheres), expected a surface under the line");
  line.mean_height = sum / n_count;
}

// ---------------------------------------------------------------------------------------
// Sphere ∩ box volume
// ---------------------------------------------------------------------------------------
namespace {

// ∫_{−ρ}^{x} √(ρ² − t²) dt for x in [−ρ, ρ]
double half_disc_integral(double x, double rho) {
  const double u = std::clamp(x / rho, -1.0, 1.0);
  return 0.5 * rho * rho * (u * std::sqrt(std::max(0.0, 1.0 - u * u)) + std::asin(u)) +
         0.25 * kPi * rho * rho;
}

// Area of the disc (centre 0, radius ρ) ∩ {x ≤ X, y ≤ Y}: ∫ clamp(Y + s(t), 0, 2 s(t)) dt
double disc_quadrant_area(double X, double Y, double rho) {
  if (rho <= 0.0 || X <= -rho || Y <= -rho) return 0.0;
  const double x = std::min(X, rho);
  auto S = [rho](double t) { return half_disc_integral(t, rho); };
  if (Y >= rho) return 2.0 * S(x);
  const double w = std::sqrt(rho * rho - Y * Y);
  // Band |t| < w: the chord y = Y cuts the disc, the strip contributes Y + s(t)
  auto band = [&](double xe) { return Y * (xe + w) + S(xe) - S(-w); };
  if (Y >= 0.0) {
    double f = 2.0 * S(std::min(x, -w));
    if (x > -w) f += band(std::min(x, w));
    if (x > w) f += 2.0 * (S(x) - S(w));
    return f;
  }
  return x > -w ? band(std::min(x, w)) : 0.0;
}

// Area of the disc (centre 0, radius ρ) ∩ [x0, x1] × [y0, y1]
double disc_rect_area(double rho, double x0, double x1, double y0, double y1) {
  return disc_quadrant_area(x1, y1, rho) - disc_quadrant_area(x0, y1, rho) -
         disc_quadrant_area(x1, y0, rho) + disc_quadrant_area(x0, y0, rho);
}

// 16-point Gauss–Legendre nodes and weights on [−1, 1] (positive half)
constexpr std::array<double, 8> kGlX = {
    0.0950125098376374, 0.2816035507792589, 0.4580167776572274, 0.6178762444026438,
    0.7554044083550030, 0.8656312023878318, 0.9445750230732326, 0.9894009349916499};
constexpr std::array<double, 8> kGlW = {
    0.1894506104550685, 0.1826034150449236, 0.1691565193950025, 0.1495959888165767,
    0.1246289712555339, 0.0951585116824928, 0.0622535239386479, 0.0271524594117541};

}  // namespace

double sphere_volume_in_box(const Vec3& c, double r, const Vec3& lo, const Vec3& hi) {
  // Signed distances from the centre to the six faces (positive inside)
  int n_cut = 0;
  double cut_d = 0.0;
  for (int k = 0; k < 3; ++k) {
    for (double d : {c[k] - lo[k], hi[k] - c[k]}) {
      if (d <= -r) return 0.0;
      if (d < r) {
        ++n_cut;
        cut_d = d;
      }
    }
  }
  const double v_sphere = 4.0 / 3.0 * kPi * r * r * r;
  if (n_cut == 0) return v_sphere;
  // One face: sphere minus the cap of height h = r − d, V_cap = π h² (3r − h) / 3
  if (n_cut == 1) {
    const double h = r - cut_d;
    return v_sphere - kPi * h * h * (3.0 * r - h) / 3.0;
  }
  // Several faces: ∫ A(z) dz, A the disc ∩ rectangle area of the slice at height z
  const double za = std::max(lo.z(), c.z() - r), zb = std::min(hi.z(), c.z() + r);
  if (zb <= za) return 0.0;
  const double x0 = lo.x() - c.x(), x1 = hi.x() - c.x();
  const double y0 = lo.y() - c.y(), y1 = hi.y() - c.y();
  // Break the z range where the slice radius ρ(z) meets a face or a corner
  std::array<double, 20> brk{};
  int nb = 0;
  brk[nb++] = za;
  brk[nb++] = zb;
  auto add_radius = [&](double t) {
    if (t <= 0.0 || t >= r) return;
    const double dz = std::sqrt(r * r - t * t);
    for (double z : {c.z() - dz, c.z() + dz})
      if (z > za && z < zb) brk[nb++] = z;
  };
  for (double t : {x0, x1, y0, y1}) add_radius(std::abs(t));
  for (double tx : {x0, x1})
    for (double ty : {y0, y1}) add_radius(std::hypot(tx, ty));
  std::sort(brk.begin(), brk.begin() + nb);
  constexpr int kPanels = 3;  // sub-panels of 16 Gauss points per piece
  // Each piece with z = a + (b − a)(3s² − 2s³): smooths the (z − z_b)^{3/2} kinks
  double v = 0.0;
  for (int p = 0; p + 1 < nb; ++p) {
    const double a = brk[p], b = brk[p + 1];
    if (b - a <= 0.0) continue;
    for (int panel = 0; panel < kPanels; ++panel)
    for (int q = 0; q < 8; ++q) {
      for (double sgn : {-1.0, 1.0}) {
        const double s = (panel + 0.5 * (1.0 + sgn * kGlX[q])) / kPanels;
        const double z = a + (b - a) * s * s * (3.0 - 2.0 * s);
        const double jac = (b - a) * 6.0 * s * (1.0 - s) * 0.5 / kPanels;
        const double dz = z - c.z();
        const double rho = std::sqrt(std::max(0.0, r * r - dz * dz));
        v += kGlW[q] * jac * disc_rect_area(rho, x0, x1, y0, y1);
      }
    }
  }
  return v;
}

PorosityResult porosity_in_box(std::span<const Vec3> position, std::span<const double> radius,
                               const Vec3& lo, const Vec3& hi, double particle_density) {
  require(position.size() == radius.size(),
          "porosity_in_box: found " + std::to_string(position.size()) + " positions and " +
              std::to_string(radius.size()) + " radii, expected equal sizes");
  const Vec3 size = hi - lo;
  require(size.minCoeff() > 0.0, "porosity_in_box: box has a non-positive side, expected hi > lo");
  PorosityResult out;
  out.box_volume = size.prod();
  // Σ clipped sphere volumes (overlaps between spheres neglected, PHYSICS §1)
  double solid = 0.0;
  for (std::size_t k = 0; k < radius.size(); ++k)
    solid += sphere_volume_in_box(position[k], radius[k], lo, hi);
  out.solid_volume = solid;
  out.porosity = 1.0 - solid / out.box_volume;
  out.bulk_density = particle_density * (1.0 - out.porosity);
  return out;
}

}  // namespace drilos::core
