// Pendular bridge at imposed suction: the exact Laplace–Young meniscus (first integral and
// one quadrature) and the toroidal approximation (see bridge.hpp for the equations).
//
// Everything inside works in units of R* (lengths) and γ (forces per length): the
// dimensionless suction is t = pc R* / γ, a1 = R1/R*, a2 = R2/R*.
#include "drilos/core/bridge.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "drilos/base/error.hpp"
#include "coupling/brent.hpp"

namespace drilos::core {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMinusInf = -std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------
// Exact Laplace–Young bridge (Orr, Scriven & Rivas 1975)
// ---------------------------------------------------------------------------------------

// 16-point Gauss–Legendre nodes (positive half) and weights on [-1, 1].
constexpr std::array<double, 8> kGlX = {0.0950125098376374, 0.2816035507792589,
                                        0.4580167776572274, 0.6178762444026438,
                                        0.7554044083550030, 0.8656312023878318,
                                        0.9445750230732326, 0.9894009349916499};
constexpr std::array<double, 8> kGlW = {0.1894506104550685, 0.1826034150449236,
                                        0.1691565193950025, 0.1495959888165767,
                                        0.1246289712555339, 0.0951585116824928,
                                        0.0622535239386479, 0.0271524594117541};

// Axial distance from the neck to the point of tangent angle psi_k:
// x = ∫₀^ψk y cos ψ / sqrt(cos²ψ + t φ) dψ, with φ = F/(π γ R*) = 2 n + t n² and
// y(ψ) = φ / (cos ψ + sqrt(cos²ψ + t φ)) (root of t y² + 2 y cos ψ − φ = 0, cancellation-free).
double ly_axial(double psi_k, double t, double phi) {
  // Nodes ψ = h (1 ± x_i), h = ψk / 2: cos ψ = cos h cos(h x_i) ∓ sin h sin(h x_i), one
  // sin/cos pair per node pair instead of two cosines
  double sum = 0.0;
  const double half = 0.5 * psi_k;
  const double ch = std::cos(half), sh = std::sin(half);
  for (std::size_t i = 0; i < kGlX.size(); ++i) {
    const double cx = std::cos(half * kGlX[i]), sx = std::sin(half * kGlX[i]);
    for (const double c : {ch * cx + sh * sx, ch * cx - sh * sx}) {  // cos(h(1 − x)), cos(h(1 + x))
      const double q = std::sqrt(c * c + t * phi);
      sum += kGlW[i] * (phi / (c + q)) * c / q;
    }
  }
  return half * sum;
}

struct LyShape {
  double gap;     // surface separation [R*]
  double psi_1;   // tangent angle at the contact line on sphere 1 [rad]
  double psi_2;   // on sphere 2 [rad]
};

// Bridge of neck radius n: tangency y = a_k cos ψ_k with the first integral gives
// cos²ψ_k = φ / (2 a_k + t a_k²); sphere k's centre lies x_k + a_k sin ψ_k from the neck.
// Equal spheres share ψ and the quadrature.
LyShape ly_shape(double n, double t, double a1, double a2) {
  const double phi = 2.0 * n + t * n * n;
  const double c1 = std::min(1.0, std::sqrt(phi / (2.0 * a1 + t * a1 * a1)));
  const double p1 = std::acos(c1);
  const double half_1 = ly_axial(p1, t, phi) + a1 * std::sin(p1);
  if (a1 == a2) return {2.0 * half_1 - a1 - a2, p1, p1};
  const double c2 = std::min(1.0, std::sqrt(phi / (2.0 * a2 + t * a2 * a2)));
  const double p2 = std::acos(c2);
  const double centres = half_1 + ly_axial(p2, t, phi) + a2 * std::sin(p2);
  return {centres - a1 - a2, p1, p2};
}

struct LyPeak {
  double neck;  // neck radius at rupture [R*]
  double gap;   // rupture distance [R*]
};

// Scan of gap(n) in log n on [1e-7, 1 − 1e-9] × min(a1, a2).
constexpr int kScan = BridgeSolver::kScan;
double scan_log_neck(int i, double lmin, double lmax) { return lmin + (lmax - lmin) * i / (kScan - 1); }

// Turning point of gap(n): largest gap over the neck radius, scan in log n then Brent's
// parabolic search between the best scan point's neighbours. If `stable` is given, it
// receives the stable branch as a table (peak, scan points right of it, the capped neck
// min(a1, a2)(1 − 1e-12)) of decreasing gaps, the brackets of ly_bridge.
LyPeak ly_peak(double t, double a1, double a2, BridgeSolver::StableBranch* stable = nullptr) {
  const double n_max = std::min(a1, a2);
  const double lmin = std::log(1e-7 * n_max), lmax = std::log(n_max * (1.0 - 1e-9));
  std::array<double, kScan> g_scan{};
  int best = 0;
  for (int i = 0; i < kScan; ++i) {
    g_scan[static_cast<std::size_t>(i)] = ly_shape(std::exp(scan_log_neck(i, lmin, lmax)), t, a1, a2).gap;
    if (g_scan[static_cast<std::size_t>(i)] > g_scan[static_cast<std::size_t>(best)]) best = i;
  }
  const double lo = scan_log_neck(std::max(best - 1, 0), lmin, lmax);
  const double hi = scan_log_neck(std::min(best + 1, kScan - 1), lmin, lmax);
  const double l_best = scan_log_neck(best, lmin, lmax), g_best = g_scan[static_cast<std::size_t>(best)];
  const auto gap_of = [&](double l) { return ly_shape(std::exp(l), t, a1, a2).gap; };
  const solver_detail::Maximum m = solver_detail::brent_maximum(gap_of, lo, hi, l_best, g_best, 1e-10, 1e-12, 100);
  const LyPeak peak = m.value >= g_best ? LyPeak{std::exp(m.x), m.value} : LyPeak{std::exp(l_best), g_best};
  if (stable) {
    auto& s = *stable;
    s.size = 0;
    s.neck[0] = peak.neck;
    s.gap[0] = peak.gap;
    s.size = 1;
    for (int i = best + 1; i < kScan; ++i) {
      const double n = std::exp(scan_log_neck(i, lmin, lmax));
      if (!(n > peak.neck)) continue;
      s.neck[static_cast<std::size_t>(s.size)] = n;
      s.gap[static_cast<std::size_t>(s.size)] = g_scan[static_cast<std::size_t>(i)];
      ++s.size;
    }
    const double n_cap = n_max * (1.0 - 1e-12);
    s.neck[static_cast<std::size_t>(s.size)] = n_cap;
    s.gap[static_cast<std::size_t>(s.size)] = ly_shape(n_cap, t, a1, a2).gap;
    ++s.size;
  }
  return peak;
}

// Stable bridge at `gap` ≤ rupture: gap(n) decreases on [n_peak, min(a1, a2)]; Brent's root
// search in the table interval holding `gap` (to 1e-13 of the neck radius). A bridge wider
// than the smaller sphere's equator at this gap is capped there.
PendularBridge ly_bridge(double gap, double t, double a1, double a2, const LyPeak& peak,
                         const BridgeSolver::StableBranch& stable) {
  PendularBridge b;
  if (gap > peak.gap) return b;
  const int last = stable.size - 1;
  double n = stable.neck[static_cast<std::size_t>(last)];
  LyShape s{};
  bool have_shape = false;
  if (stable.gap[static_cast<std::size_t>(last)] < gap) {
    // First table interval whose far end is below the gap: gap(lo) ≥ gap > gap(hi)
    int k = 0;
    while (k + 1 < last && !(stable.gap[static_cast<std::size_t>(k + 1)] < gap)) ++k;
    const double lo = stable.neck[static_cast<std::size_t>(k)], hi = stable.neck[static_cast<std::size_t>(k + 1)];
    double last_n = 0.0;
    const auto residual = [&](double x) {
      s = ly_shape(x, t, a1, a2);
      last_n = x;
      return s.gap - gap;
    };
    n = solver_detail::brent_root(residual, lo, hi, stable.gap[static_cast<std::size_t>(k)] - gap,
                                  stable.gap[static_cast<std::size_t>(k + 1)] - gap, 1e-13 * hi, 100);
    have_shape = last_n == n;
  }
  if (!have_shape) s = ly_shape(n, t, a1, a2);
  b.exists = true;
  b.neck_radius = n;
  b.force = kPi * (2.0 * n + t * n * n);  // F/(γ R*) = π φ
  b.filling_angle_1 = 0.5 * kPi - s.psi_1;
  b.filling_angle_2 = 0.5 * kPi - s.psi_2;
  b.rupture_distance = peak.gap;
  return b;
}

// ---------------------------------------------------------------------------------------
// Toroidal approximation (Lian, Thornton & Adams 1993)
// ---------------------------------------------------------------------------------------

struct Torus {
  double neck;  // n [R*]
  double x_o;   // meniscus-circle centre, axial from sphere 1's centre [R*]
  double y_o;   // meniscus-circle centre, radial [R*]
};

// Meniscus circle of radius rho tangent to both spheres at centre distance d (law of cosines).
Torus torus(double a1, double a2, double d, double rho) {
  const double s1 = a1 + rho, s2 = a2 + rho;
  const double x = (d * d + s1 * s1 - s2 * s2) / (2.0 * d);
  const double y2 = s1 * s1 - x * x;
  if (y2 <= 0.0) return {-rho, x, 0.0};
  const double y = std::sqrt(y2);
  return {y - rho, x, y};
}

// Neck curvature h(rho) = 1/rho − 1/n; −∞ where the neck closes or leaves the span between
// the two spheres (the toroid no longer describes a bridge).
double torus_curvature(double a1, double a2, double d, double rho) {
  const Torus tor = torus(a1, a2, d, rho);
  if (tor.neck <= 0.0 || tor.x_o <= 0.0 || tor.x_o >= d) return kMinusInf;
  return 1.0 / rho - 1.0 / tor.neck;
}

constexpr int kRhoGrid = 160;
constexpr double kRhoMin = 1e-7, kRhoMax = 20.0;
double rho_grid(int i) {
  return kRhoMin * std::exp(std::log(kRhoMax / kRhoMin) * i / (kRhoGrid - 1));
}

struct TorusPeak {
  double rho = 0.0;    // where h is largest [R*]
  double h = kMinusInf;
  int right = 0;       // first grid index right of the peak
};

// Peak of h(rho): grid scan then golden section in log rho.
TorusPeak torus_peak(double a1, double a2, double d) {
  int best = -1;
  double hbest = kMinusInf;
  for (int i = 0; i < kRhoGrid; ++i) {
    const double h = torus_curvature(a1, a2, d, rho_grid(i));
    if (h > hbest) { hbest = h; best = i; }
  }
  TorusPeak p;
  if (best < 0) return p;
  double lo = std::log(rho_grid(std::max(best - 1, 0)));
  double hi = std::log(rho_grid(std::min(best + 1, kRhoGrid - 1)));
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = hi - phi * (hi - lo), b = lo + phi * (hi - lo);
  double ha = torus_curvature(a1, a2, d, std::exp(a)), hb = torus_curvature(a1, a2, d, std::exp(b));
  for (int it = 0; it < 60 && hi - lo > 1e-13; ++it) {
    if (ha > hb) { hi = b; b = a; hb = ha; a = hi - phi * (hi - lo); ha = torus_curvature(a1, a2, d, std::exp(a)); }
    else         { lo = a; a = b; ha = hb; b = lo + phi * (hi - lo); hb = torus_curvature(a1, a2, d, std::exp(b)); }
  }
  const double rho_g = std::exp(0.5 * (lo + hi));
  const double h_g = torus_curvature(a1, a2, d, rho_g);
  p.rho = h_g > hbest ? rho_g : rho_grid(best);
  p.h = std::max(h_g, hbest);
  p.right = best + 1;
  return p;
}

PendularBridge torus_bridge(double gap, double t, double a1, double a2) {
  PendularBridge out;
  const double d = a1 + a2 + gap;
  const TorusPeak p = torus_peak(a1, a2, d);
  if (!(p.h >= t)) return out;
  // Stable root right of the peak: bracket on the grid, then bisection in log rho
  double lo = p.rho, hi = -1.0;
  for (int i = p.right; i < kRhoGrid; ++i) {
    const double rho = rho_grid(i);
    if (rho > lo && torus_curvature(a1, a2, d, rho) < t) { hi = rho; break; }
  }
  if (hi < 0.0) return out;  // bridge larger than the model covers
  for (int it = 0; it < 100 && hi - lo > 1e-14 * hi; ++it) {
    const double mid = std::sqrt(lo * hi);
    if (torus_curvature(a1, a2, d, mid) >= t) lo = mid; else hi = mid;
  }
  const Torus tor = torus(a1, a2, d, std::sqrt(lo * hi));
  out.exists = true;
  out.neck_radius = tor.neck;
  out.force = 2.0 * kPi * tor.neck + kPi * tor.neck * tor.neck * t;  // gorge method
  out.filling_angle_1 = std::atan2(tor.y_o, tor.x_o);
  out.filling_angle_2 = std::atan2(tor.y_o, d - tor.x_o);
  return out;
}

double torus_rupture(double t, double a1, double a2) {
  const auto exists = [&](double gap) { return torus_peak(a1, a2, a1 + a2 + gap).h >= t; };
  if (!exists(0.0)) return 0.0;
  double lo = 0.0, hi = 0.05;
  while (exists(hi) && hi < 1e3) { lo = hi; hi *= 2.0; }
  for (int it = 0; it < 60 && hi - lo > 1e-12 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (exists(mid)) lo = mid; else hi = mid;
  }
  return lo;
}

// ---------------------------------------------------------------------------------------

void check_inputs(double r1, double r2, double suction, double gamma) {
  if (!(r1 > 0.0) || !(r2 > 0.0))
    fail("", "pendular bridge", "radii " + std::to_string(r1) + ", " + std::to_string(r2) + " m",
         "positive radii");
  if (!(suction > 0.0))
    fail("", "pendular bridge", "suction " + std::to_string(suction) + " Pa", "suction > 0");
  if (!(gamma > 0.0))
    fail("", "pendular bridge", "surface tension " + std::to_string(gamma) + " N/m", "gamma > 0");
}

// Back to SI: lengths × R*, force × γ R*.
PendularBridge to_si(PendularBridge b, double rs, double gamma) {
  b.force *= gamma * rs;
  b.neck_radius *= rs;
  b.rupture_distance *= rs;
  return b;
}

}  // namespace

PendularBridge pendular_bridge(double r1, double r2, double gap, double suction, double gamma,
                               BridgeLaw law) {
  BridgeSolver solver(suction, gamma, law);
  return solver(r1, r2, gap);
}

double bridge_rupture_distance(double r1, double r2, double suction, double gamma,
                               BridgeLaw law) {
  check_inputs(r1, r2, suction, gamma);
  const double rs = bridge_effective_radius(r1, r2);
  const double t = suction * rs / gamma;
  if (law == BridgeLaw::toroidal) return torus_rupture(t, r1 / rs, r2 / rs) * rs;
  return ly_peak(t, r1 / rs, r2 / rs).gap * rs;
}

BridgeSolver::BridgeSolver(double suction, double gamma, BridgeLaw law)
    : suction_(suction), gamma_(gamma), law_(law) {
  check_inputs(1.0, 1.0, suction, gamma);
}

BridgeSolver::Entry& BridgeSolver::entry(double r1, double r2) {
  for (Entry& e : cache_)
    if (e.r1 == r1 && e.r2 == r2) return e;
  // New pair of radii: its rupture distance at this suction [R*]
  const double rs = bridge_effective_radius(r1, r2);
  const double t = suction_ * rs / gamma_;
  Entry e{r1, r2, 0.0, 0.0, {}, std::nullopt};
  if (law_ == BridgeLaw::toroidal) {
    e.rupture = torus_rupture(t, r1 / rs, r2 / rs);
  } else {
    const LyPeak p = ly_peak(t, r1 / rs, r2 / rs, &e.stable);
    e.rupture = p.gap;
    e.neck_at_rupture = p.neck;
  }
  if (cache_.size() >= 64) cache_.erase(cache_.begin());  // bounded: polydisperse packings
  cache_.push_back(e);
  return cache_.back();
}

PendularBridge BridgeSolver::operator()(double r1, double r2, double gap) {
  check_inputs(r1, r2, suction_, gamma_);
  // The law is symmetric: one cache entry per pair, smaller radius first
  const bool swapped = r1 > r2;
  if (swapped) std::swap(r1, r2);
  Entry& e = entry(r1, r2);
  const double rs = bridge_effective_radius(r1, r2);
  const double g = std::max(gap, 0.0) / rs;
  PendularBridge b;
  b.rupture_distance = e.rupture;
  if (g > e.rupture) return to_si(b, rs, gamma_);
  // Touching and overlapping spheres all carry the bridge at gap 0 of their pair: solved once
  // per pair and suction (most bridges of a drained packing), the same bits every time
  const bool touching = g == 0.0 && !std::signbit(g);
  if (touching && e.at_contact) {
    b = *e.at_contact;
  } else {
    const double t = suction_ * rs / gamma_;
    if (law_ == BridgeLaw::toroidal) {
      b = torus_bridge(g, t, r1 / rs, r2 / rs);
      b.rupture_distance = e.rupture;
    } else {
      b = ly_bridge(g, t, r1 / rs, r2 / rs, LyPeak{e.neck_at_rupture, e.rupture}, e.stable);
    }
    if (touching) e.at_contact = b;
  }
  if (swapped) std::swap(b.filling_angle_1, b.filling_angle_2);
  return to_si(b, rs, gamma_);
}

}  // namespace drilos::core
