// Pore and throat geometry primitives.
//
// Throats: each facet's three spheres cut its plane in three circles. The inscribed circle is
// the planar Apollonius problem |x − p_i| = r_i + ρ, reduced to a quadratic in ρ by
// subtracting the equations pairwise. The entry radius is the Mayer–Stowe–Princen balance
// (Princen 1969; Joekar-Niasar et al. 2010; Yuan & Chareyre 2017; seed Eq. 2–5, contact
// angle 0): for a trial meniscus radius r the non-wetting region is the void area minus three
// wetted corners, each bounded by an arc of radius r tangent to two circles; the entry radius
// solves pc A_NW = γ (L_NW + L_NS) with pc = γ / r, i.e. f(r) = L_NW + L_NS − A_NW / r = 0,
// bracketed between half the widest gap and the inscribed radius (safeguarded secant).
#include "pore/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Dense>

namespace drilos::core::pore_detail {

namespace {

constexpr double kPi = std::numbers::pi;

double clamp_cos(double c) { return std::clamp(c, -1.0, 1.0); }

// Angle at the vertex between sides a and b of a triangle whose opposite side is c.
double law_of_cosines_angle(double a, double b, double c) {
  if (a <= 0.0 || b <= 0.0) return 0.0;
  return std::acos(clamp_cos((a * a + b * b - c * c) / (2.0 * a * b)));
}

// Smallest positive root of A ρ² + B ρ + C = 0 (NaN if none); `scale` sets what counts as a
// vanishing leading coefficient.
double smallest_positive_root(double A, double B, double C, double scale) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (std::abs(A) <= 1e-14 * std::max(1.0, std::abs(B) / std::max(scale, 1e-300))) {
    if (B == 0.0) return nan;
    const double x = -C / B;
    return x > 0.0 ? x : nan;
  }
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0.0) return nan;
  // Numerically stable pair of roots
  const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
  double x1 = q / A;
  double x2 = (q != 0.0) ? C / q : x1;
  if (x1 > x2) std::swap(x1, x2);
  if (x1 > 0.0) return x1;
  if (x2 > 0.0) return x2;
  return nan;
}

// Planar facet in local 2D coordinates: p[0] at the origin, p[1] on the x axis, p[2] above.
struct Facet2 {
  Eigen::Vector2d p[3];
  double r[3];
  double d[3];      // d[k] = length of the side opposite vertex k
  double theta[3];  // interior angle at vertex k [rad]
  double area;      // triangle area [m²]
};

Facet2 to_plane(const std::array<Vec3, 3>& c, const std::array<double, 3>& r) {
  Facet2 f{};
  const Vec3 e01 = c[1] - c[0];
  const Vec3 e02 = c[2] - c[0];
  const double l01 = e01.norm();
  f.p[0] = {0.0, 0.0};
  f.p[1] = {l01, 0.0};
  if (l01 > 0.0) {
    const Vec3 ex = e01 / l01;
    const double x2 = e02.dot(ex);
    const double y2 = (e02 - x2 * ex).norm();
    f.p[2] = {x2, y2};
  } else {
    f.p[2] = {e02.norm(), 0.0};
  }
  for (int k = 0; k < 3; ++k) f.r[k] = r[k];
  f.d[0] = (f.p[2] - f.p[1]).norm();
  f.d[1] = (f.p[2] - f.p[0]).norm();
  f.d[2] = (f.p[1] - f.p[0]).norm();
  // Interior angles from the side vectors (exact for degenerate triangles: 0 or π)
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d u = f.p[(k + 1) % 3] - f.p[k];
    const Eigen::Vector2d v = f.p[(k + 2) % 3] - f.p[k];
    f.theta[k] = std::atan2(std::abs(u.x() * v.y() - u.y() * v.x()), u.dot(v));
  }
  f.area = 0.5 * std::abs(f.p[1].x() * f.p[2].y() - f.p[1].y() * f.p[2].x());
  return f;
}

// Inscribed circle (centre inside the triangle); NaN if none.
double inscribed_circle(const Facet2& f) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double scale = f.d[0] + f.d[1] + f.d[2] + f.r[0] + f.r[1] + f.r[2];
  // Rows p_i · x = b_i + ρ k_i for i = 1, 2 (p_0 = origin)
  const double det = f.p[1].x() * f.p[2].y() - f.p[1].y() * f.p[2].x();
  if (!(std::abs(det) > 1e-12 * scale * scale)) return nan;
  Eigen::Matrix2d M;
  M << f.p[1].x(), f.p[1].y(), f.p[2].x(), f.p[2].y();
  Eigen::Vector2d b, k;
  for (int i = 1; i <= 2; ++i) {
    b[i - 1] = 0.5 * (f.p[i].squaredNorm() - f.r[i] * f.r[i] + f.r[0] * f.r[0]);
    k[i - 1] = -(f.r[i] - f.r[0]);
  }
  const Eigen::Matrix2d Minv = M.inverse();
  const Eigen::Vector2d u = Minv * b, v = Minv * k;
  // |u + ρ v|² = (r_0 + ρ)²
  const double A = v.squaredNorm() - 1.0;
  const double B = 2.0 * (u.dot(v) - f.r[0]);
  const double C = u.squaredNorm() - f.r[0] * f.r[0];
  const double rho = smallest_positive_root(A, B, C, scale);
  if (!(rho > 0.0)) return nan;
  // Centre must lie in the triangle (barycentric coordinates ≥ −tolerance)
  const Eigen::Vector2d x = u + rho * v;
  const double l1 = (f.p[1].x() * x.y() - f.p[1].y() * x.x()) / det;          // weight of p2
  const double l2 = (x.x() * f.p[2].y() - x.y() * f.p[2].x()) / det;          // weight of p1
  const double l0 = 1.0 - l1 - l2;
  const double tol = -1e-9;
  if (l0 < tol || l1 < tol || l2 < tol) return nan;
  return rho;
}

// Triangle angle θ from sin²(θ/2) = p / q and cos²(θ/2) = c / q (p + c = q), through the
// better conditioned of the two.
double half_angle(double p, double c, double q) {
  return p < c ? 2.0 * std::asin(std::sqrt(p / q)) : 2.0 * std::acos(std::sqrt(c / q));
}

// MS-P balance f(r) = L_NW + L_NS − A_NW / r (seed Eq. 2–4 with θ = 0, divided by γ).
double msp_balance(const Facet2& f, double void_area_no_lens, double r) {
  double corner_area = 0.0, l_nw = 0.0;
  double corner_angle[3] = {0.0, 0.0, 0.0};  // Σ over its two corners of the angle at vertex k
  for (int k = 0; k < 3; ++k) {
    // Corner between circles j and l (the pair opposite vertex k)
    const int j = (k + 1) % 3, l = (k + 2) % 3;
    const double d = f.d[k];
    const double rj = f.r[j], rl = f.r[l];
    const double a = rj + r, b = rl + r;
    // Triangle (centre j, centre l, meniscus centre O), sides d, a, b, from the differences
    // u = d + a − b, v = d + b − a, w = a + b − d (r cancels from u and v) by the half-angle
    // formulas and Heron: no cancellation even when circle l is a wall circle 1e4 × the
    // facet (the law of cosines there lost all digits of the small angle at its centre)
    double aj = 0.0, al = 0.0, tri = 0.0;  // angles at centres j and l, triangle area
    if (d > 0.0) {
      const double u = std::max(0.0, (d - rl) + rj), v = std::max(0.0, (d - rj) + rl);
      const double w = std::max(0.0, 2.0 * r - ((d - rl) - rj)), s4 = d + a + b;
      aj = half_angle(w * v, u * s4, 4.0 * d * a);
      al = half_angle(w * u, v * s4, 4.0 * d * b);
      tri = 0.25 * std::sqrt(s4 * u * v * w);
    }
    const double ao = std::max(0.0, kPi - aj - al);  // at the meniscus centre O
    corner_area += tri - 0.5 * (rj * rj * aj + rl * rl * al + r * r * ao);
    l_nw += r * ao;
    corner_angle[j] += aj;
    corner_angle[l] += al;
  }
  double l_ns = 0.0;
  for (int k = 0; k < 3; ++k) l_ns += f.r[k] * std::max(0.0, f.theta[k] - corner_angle[k]);
  const double a_nw = void_area_no_lens - corner_area;
  return l_nw + l_ns - a_nw / r;
}

// Root of the MS-P balance in [lo, hi], f(lo) < 0 < f(hi), to `tol` [m].
//
// Search in s = sqrt(r − lo). At r = lo the widest corner's meniscus closes
// and the balance has a square-root branch point; it is smooth in s. Secant steps through
// the last two iterates while they stay inside the bracket [a, b] (which always holds the
// root), bisection otherwise; stops when the next step changes r by less than `tol`
// (superlinear convergence: the error is then far below it) or the bracket is below it,
// and returns that next iterate: ~4 balance evaluations per throat in all (regula falsi
// with the Illinois modification took ~6 on sphere facets, ~13 on wall facets).
double secant_root(const Facet2& f, double void_area, double lo, double hi, double f_lo, double f_hi,
                   double tol, int max_iterations) {
  double a = 0.0, b = std::sqrt(hi - lo);
  double s_prev = a, f_prev = f_lo, s_last = b, f_last = f_hi;
  auto next_point = [&] {
    double t = f_last != f_prev ? s_last - f_last * (s_last - s_prev) / (f_last - f_prev) : 0.5 * (a + b);
    if (!(t > a && t < b)) t = 0.5 * (a + b);
    return t;
  };
  double s_x = next_point();
  double x = lo + s_x * s_x;
  for (int it = 0; it < max_iterations; ++it) {
    const double fx = msp_balance(f, void_area, x);
    if (fx == 0.0) break;
    (fx < 0.0 ? a : b) = s_x;
    s_prev = s_last;
    f_prev = f_last;
    s_last = s_x;
    f_last = fx;
    const double s_next = next_point();
    const double x_next = lo + s_next * s_next;
    const bool done = std::abs(x_next - x) <= tol || (b - a) * (b + a) <= tol;
    s_x = s_next;
    x = x_next;
    if (done) break;
  }
  return x;
}

}  // namespace

double lens_area(double d, double a, double b) {
  if (d >= a + b) return 0.0;
  const double rmin = std::min(a, b), rmax = std::max(a, b);
  if (d <= rmax - rmin) return kPi * rmin * rmin;  // one disc inside the other
  const double alpha = law_of_cosines_angle(d, a, b);  // half-angle at centre of a
  const double beta = law_of_cosines_angle(d, b, a);
  return a * a * (alpha - 0.5 * std::sin(2.0 * alpha)) + b * b * (beta - 0.5 * std::sin(2.0 * beta));
}

double angle_between(const Vec3& u, const Vec3& v) { return std::atan2(u.cross(v).norm(), u.dot(v)); }

ThroatRadii throat_radii(const std::array<Vec3, 3>& c, const std::array<double, 3>& r,
                         double rel_tolerance, int max_iterations) {
  ThroatRadii out;
  const Facet2 f = to_plane(c, r);
  // Widest gap between two circles of the facet
  double g_max = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) g_max = std::max(g_max, f.d[k] - f.r[(k + 1) % 3] - f.r[(k + 2) % 3]);
  // Inscribed circle; when none is centred inside the triangle (slivers, collinear facets)
  // the opening is bounded by half the widest gap and by the triangle's own incircle
  // (2 area / perimeter): a sliver is nearly closed, an exactly collinear facet closed
  double r_ins = inscribed_circle(f);
  if (!(r_ins > 0.0)) {
    const double incircle = 2.0 * f.area / (f.d[0] + f.d[1] + f.d[2]);
    r_ins = g_max > 0.0 && incircle > 0.0 ? std::min(0.5 * g_max, incircle) : 0.0;
  }
  out.inscribed = r_ins;
  if (!(r_ins > 0.0)) return out;  // closed by overlaps
  // Void area without lens corrections (they cancel between void and corners in A_NW)
  double void_area = f.area;
  for (int k = 0; k < 3; ++k) void_area -= 0.5 * f.r[k] * f.r[k] * f.theta[k];
  // Bracket [half the widest gap, inscribed radius]
  double lo = std::max(0.5 * g_max, 1e-9 * r_ins);
  double hi = r_ins;
  if (lo >= hi) {
    out.entry = hi;
    return out;
  }
  // Root below the bracket: wide open facet, the gap rules
  const double f_lo = msp_balance(f, void_area, lo);
  if (!(f_lo < 0.0)) {
    out.entry = g_max > 0.0 ? lo : 0.0;
    return out;
  }
  // Root above: the inscribed circle rules
  const double f_hi = msp_balance(f, void_area, hi);
  if (!(f_hi > 0.0)) {
    out.entry = hi;
    return out;
  }
  const double tol = rel_tolerance * r_ins;
  out.entry = secant_root(f, void_area, lo, hi, f_lo, f_hi, tol, max_iterations);
  return out;
}

double inscribed_sphere(const Vec3* c, const double* r, int n_spheres, const Plane* planes,
                        Vec3* centre) {
  // Shift the origin to sphere 0; three linear equations x = u + ρ v, then sphere 0's
  // quadratic |u + ρ v|² = (r_0 + ρ)²
  Eigen::Matrix3d M;
  Eigen::Vector3d b, k;
  double scale = r[0];
  int row = 0;
  for (int i = 1; i < n_spheres; ++i, ++row) {
    const Vec3 p = c[i] - c[0];
    M.row(row) = p.transpose();
    b[row] = 0.5 * (p.squaredNorm() - r[i] * r[i] + r[0] * r[0]);
    k[row] = -(r[i] - r[0]);
    scale = std::max(scale, p.norm() + r[i]);
  }
  for (int j = 0; j < 4 - n_spheres; ++j, ++row) {
    M.row(row) = planes[j].n.transpose();
    b[row] = planes[j].offset - planes[j].n.dot(c[0]);
    k[row] = 1.0;
    scale = std::max(scale, std::abs(planes[j].height(c[0])));
  }
  // Degenerate (flat) cells have no unique tangent sphere: |det| relative to Π |row|
  const double det = M.determinant();
  const double row_scale = M.row(0).norm() * M.row(1).norm() * M.row(2).norm();
  if (!(std::abs(det) > 1e-12 * row_scale)) return 0.0;
  const Eigen::Matrix3d Minv = M.inverse();
  const Eigen::Vector3d u = Minv * b, v = Minv * k;
  const double A = v.squaredNorm() - 1.0;
  const double B = 2.0 * (u.dot(v) - r[0]);
  const double C = u.squaredNorm() - r[0] * r[0];
  const double rho = smallest_positive_root(A, B, C, scale);
  if (!(rho > 0.0) || !std::isfinite(rho)) return 0.0;
  if (centre) *centre = c[0] + u + rho * v;
  return rho;
}

}  // namespace drilos::core::pore_detail

namespace drilos::core::pore_geometry {

double inscribed_circle_radius(const std::array<Vec3, 3>& c, const std::array<double, 3>& r) {
  return pore_detail::throat_radii(c, r, 1e-10, 0).inscribed;
}

double msp_entry_radius(const std::array<Vec3, 3>& c, const std::array<double, 3>& r,
                        double rel_tolerance, int max_iterations) {
  return pore_detail::throat_radii(c, r, rel_tolerance, max_iterations).entry;
}

double inscribed_sphere_radius(const std::array<Vec3, 4>& c, const std::array<double, 4>& r,
                               Vec3* centre) {
  return pore_detail::inscribed_sphere(c.data(), r.data(), 4, nullptr, centre);
}

// Van Oosterom & Strackee (1983): tan(Ω/2) = |a·(b×c)| / (|a||b||c| + (a·b)|c| + (a·c)|b| + (b·c)|a|)
double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double num = std::abs(a.dot(b.cross(c)));
  const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
  return 2.0 * std::atan2(num, den);
}

}  // namespace drilos::core::pore_geometry
