// Inter-aggregate pore area on a fixed horizontal section (paper §2.7, §3.3, Fig. 10b).
// The section plane is rasterised in pixels; a pixel is solid when its centre lies inside
// the section disc of a sphere; a pore pixel inside the convex outline (2D hull of the
// section discs) of one aggregate is intra-aggregate, every other pore pixel is
// inter-aggregate. Cost: O(solid pixels + hull perimeter × rows), no search structure
// needed because each disc paints only the rows and columns it covers.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "drilos/base/error.hpp"
#include "drilos/core/observables.hpp"

namespace drilos::core {

namespace {

using P2 = Eigen::Vector2d;

double cross(const P2& o, const P2& a, const P2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain: counter-clockwise hull of `pts` (sorted in place) into `hull`
void convex_hull(std::vector<P2>& pts, std::vector<P2>& hull) {
  if (pts.size() < 3) {
    hull = pts;
    return;
  }
  std::sort(pts.begin(), pts.end(), [](const P2& a, const P2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  hull.resize(2 * pts.size());
  std::size_t k = 0;
  for (const P2& p : pts) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    const P2& p = pts[i];
    while (k >= t && cross(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  hull.resize(k > 1 ? k - 1 : k);
}

}  // namespace

SectionResult section_pore_area(std::span<const Vec3> position, std::span<const double> radius,
                                std::span<const std::int32_t> aggregate,
                                std::span<const std::int32_t> material, const Vec3& lo,
                                const Vec3& hi, const SectionSettings& s, SectionWorkspace& w) {
  // Validate the inputs
  const std::size_t n = radius.size();
  require(position.size() == n, "section_pore_area: found " + std::to_string(position.size()) +
                                    " positions and " + std::to_string(n) +
                                    " radii, expected equal sizes");
  require(aggregate.empty() || aggregate.size() == n,
          "section_pore_area: aggregate has " + std::to_string(aggregate.size()) +
              " entries, expected 0 or n_particles = " + std::to_string(n));
  require(material.empty() || material.size() == n,
          "section_pore_area: material has " + std::to_string(material.size()) +
              " entries, expected 0 or n_particles = " + std::to_string(n));
  require(s.pixel > 0.0, "section_pore_area: pixel = " + std::to_string(s.pixel) +
                             " m, expected > 0");
  require(s.hull_samples >= 8, "section_pore_area: hull_samples = " +
                                   std::to_string(s.hull_samples) + ", expected >= 8");
  const double z = std::isnan(s.z) ? 0.5 * (lo.z() + hi.z()) : s.z;

  // Pixels tile the box section exactly: size adjusted to (L / round(L / pixel))
  SectionResult out;
  const double lx = hi.x() - lo.x(), ly = hi.y() - lo.y();
  require(lx > 0.0 && ly > 0.0, "section_pore_area: empty box section, expected hi > lo");
  (void)check_section_resolution(lo, hi, 0.0, s.pixel, "section_pore_area");  // memory bound
  out.nx = std::max(1, static_cast<int>(std::lround(lx / s.pixel)));
  out.ny = std::max(1, static_cast<int>(std::lround(ly / s.pixel)));
  const int nx = out.nx, ny = out.ny;
  const double dx = lx / nx, dy = ly / ny;
  w.mask.assign(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), 0);

  // Rows [j0, j1] and columns [i0, i1] whose pixel centres fall in [a, b]
  auto span_of = [](double a, double b, double origin, double step, int count, int& i0, int& i1) {
    i0 = std::max(0, static_cast<int>(std::ceil((a - origin) / step - 0.5)));
    i1 = std::min(count - 1, static_cast<int>(std::floor((b - origin) / step - 0.5)));
  };

  // Paint each section disc, radius ρ = √(r² − (z − zc)²)
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3& c = position[k];
    const double dz = z - c.z();
    const double rho2 = radius[k] * radius[k] - dz * dz;
    if (rho2 <= 0.0) continue;
    const double rho = std::sqrt(rho2);
    int j0 = 0, j1 = 0;
    span_of(c.y() - rho, c.y() + rho, lo.y(), dy, ny, j0, j1);
    for (int j = j0; j <= j1; ++j) {
      const double yj = lo.y() + (j + 0.5) * dy - c.y();
      const double q = rho2 - yj * yj;
      if (q < 0.0) continue;
      const double half = std::sqrt(q);
      int i0 = 0, i1 = 0;
      span_of(c.x() - half, c.x() + half, lo.x(), dx, nx, i0, i1);
      std::uint8_t* row = w.mask.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(nx);
      for (int i = i0; i <= i1; ++i) row[i] = 1;
    }
  }

  // Group the particles cut by the plane: by aggregate; aggregate < 0 by material
  // (coating = one pseudo-aggregate); loose matrix primaries (aggregate < 0, matrix) alone
  if (!aggregate.empty()) {
    w.order.clear();
    w.group_key.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double dz = z - position[k].z();
      if (radius[k] * radius[k] - dz * dz <= 0.0) continue;
      const std::int32_t a = aggregate[k];
      const std::int32_t mat = material.empty() ? 0 : material[k];
      if (a < 0 && mat == 0) continue;
      w.group_key[k] = a >= 0 ? a : -1 - static_cast<std::int64_t>(mat);
      w.order.push_back(static_cast<std::int32_t>(k));
    }
    std::sort(w.order.begin(), w.order.end(), [&](std::int32_t p, std::int32_t q) {
      const auto kp = w.group_key[static_cast<std::size_t>(p)];
      const auto kq = w.group_key[static_cast<std::size_t>(q)];
      return kp < kq || (kp == kq && p < q);
    });

    // Per group: hull of points on its section circles, then mark the pore pixels inside
    const int ns = s.hull_samples;
    for (std::size_t g0 = 0; g0 < w.order.size();) {
      std::size_t g1 = g0;
      const auto key = w.group_key[static_cast<std::size_t>(w.order[g0])];
      w.points.clear();
      while (g1 < w.order.size() && w.group_key[static_cast<std::size_t>(w.order[g1])] == key) {
        const auto k = static_cast<std::size_t>(w.order[g1]);
        const double dz = z - position[k].z();
        const double rho = std::sqrt(radius[k] * radius[k] - dz * dz);
        for (int q = 0; q < ns; ++q) {
          const double phi = 2.0 * std::numbers::pi * q / ns;
          w.points.emplace_back(position[k].x() + rho * std::cos(phi),
                                position[k].y() + rho * std::sin(phi));
        }
        ++g1;
      }
      g0 = g1;
      convex_hull(w.points, w.hull);
      const std::size_t nh = w.hull.size();
      if (nh < 3) continue;
      double ymin = w.hull[0].y(), ymax = ymin;
      for (const P2& p : w.hull) {
        ymin = std::min(ymin, p.y());
        ymax = std::max(ymax, p.y());
      }
      // Scanline fill of the convex polygon: x range where the row meets its edges
      int j0 = 0, j1 = 0;
      span_of(ymin, ymax, lo.y(), dy, ny, j0, j1);
      for (int j = j0; j <= j1; ++j) {
        const double yj = lo.y() + (j + 0.5) * dy;
        double xa = std::numeric_limits<double>::infinity(), xb = -xa;
        for (std::size_t e = 0; e < nh; ++e) {
          const P2& p = w.hull[e];
          const P2& q = w.hull[(e + 1) % nh];
          if ((p.y() <= yj && q.y() >= yj) || (q.y() <= yj && p.y() >= yj)) {
            const double x = p.y() == q.y() ? std::min(p.x(), q.x())
                                            : p.x() + (yj - p.y()) * (q.x() - p.x()) / (q.y() - p.y());
            const double x2 = p.y() == q.y() ? std::max(p.x(), q.x()) : x;
            xa = std::min(xa, x);
            xb = std::max(xb, x2);
          }
        }
        if (!(xb >= xa)) continue;
        int i0 = 0, i1 = 0;
        span_of(xa, xb, lo.x(), dx, nx, i0, i1);
        std::uint8_t* row = w.mask.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(nx);
        for (int i = i0; i <= i1; ++i)
          if (row[i] == 0) row[i] = 2;
      }
    }
  }

  // Areas from the pixel counts
  std::int64_t n_solid = 0, n_intra = 0;
  for (std::uint8_t v : w.mask) {
    n_solid += v == 1;
    n_intra += v == 2;
  }
  const double pa = dx * dy;
  const auto n_total = static_cast<std::int64_t>(w.mask.size());
  out.solid_area = static_cast<double>(n_solid) * pa;
  out.intra_area = static_cast<double>(n_intra) * pa;
  out.pore_area = static_cast<double>(n_total - n_solid) * pa;
  out.inter_area = static_cast<double>(n_total - n_solid - n_intra) * pa;
  return out;
}

}  // namespace drilos::core

namespace drilos::core {

std::string check_section_resolution(const Vec3& lo, const Vec3& hi, double r_min, double pixel,
                                     const std::string& where) {
  if (!(pixel > 0.0) || !std::isfinite(pixel))
    fail(where, "section_pixel", std::to_string(pixel), "a finite pixel > 0 m");
  const double lx = hi.x() - lo.x(), ly = hi.y() - lo.y();
  const double nx = std::max(1.0, std::round(lx / pixel)), ny = std::max(1.0, std::round(ly / pixel));
  char buf[320];
  if (!(nx * ny <= kMaxSectionPixels)) {
    const double fit = std::sqrt(lx * ly / kMaxSectionPixels);
    std::snprintf(buf, sizeof buf,
                  "a %.3g x %.3g m section at section_pixel = %.3g m: %.3g pixels (%.3g GB)", lx, ly, pixel,
                  nx * ny, nx * ny * 1e-9);
    std::string expected = "at most 2^28 pixels: [drainage] section_pixel ≥ ";
    char f[32];
    std::snprintf(f, sizeof f, "%.3g m", fit);
    fail(where, "section observable", buf,
         expected + f + ", section = false (--no-section), or a packing in metres");
  }
  if (r_min > 0.0 && pixel > 0.5 * r_min) {
    std::snprintf(buf, sizeof buf,
                  "%s: section_pixel = %.3g m is more than half the smallest radius (%.3g m): the section "
                  "area resolves the grains by fewer than 2 pixels per radius",
                  where.c_str(), pixel, r_min);
    return buf;
  }
  return "";
}

}  // namespace drilos::core
