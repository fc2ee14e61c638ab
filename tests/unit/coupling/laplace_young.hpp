#pragma once
// Independent numerical solution of the axisymmetric Laplace–Young equation for a liquid
// bridge between two spheres at imposed suction, contact angle 0 — the reference for the
// closed-form bridge law. Test-only.
//
// The meridional profile, parametrised by arc length s from the neck (x = 0, y = y0, ψ = 0):
//   dx/ds = cos ψ,  dy/ds = sin ψ,  dψ/ds = pc/γ + cos ψ / y
// (mean curvature of the meniscus = pc/γ, meridional minus azimuthal). The profile is
// symmetric about the neck plane. Contact angle 0: the meniscus meets sphere k tangentially,
// i.e. the normal from the profile point to the axis has length R_k: y / cos ψ = R_k; the
// sphere centre is then at x + y tan ψ. Integrated with classical RK4; the contact point
// is found by bisection on the last step. Shooting on the neck radius y0 matches the
// imposed separation (the neck radius fixes the filling angles), on the stable branch
// (larger neck). Axial force through the neck: F = 2π γ y0 + π y0² pc.
#include <cmath>
#include <numbers>

namespace drilos::test {

struct LyState { double x, y, psi; };

// Units: lengths in any unit L, t = pc/γ in 1/L.
inline LyState ly_rhs(const LyState& s, double t) {
  return {std::cos(s.psi), std::sin(s.psi), t + std::cos(s.psi) / s.y};
}
inline LyState ly_rk4(const LyState& s, double t, double h) {
  const auto add = [](const LyState& a, const LyState& k, double f) {
    return LyState{a.x + f * k.x, a.y + f * k.y, a.psi + f * k.psi};
  };
  const LyState k1 = ly_rhs(s, t);
  const LyState k2 = ly_rhs(add(s, k1, 0.5 * h), t);
  const LyState k3 = ly_rhs(add(s, k2, 0.5 * h), t);
  const LyState k4 = ly_rhs(add(s, k3, h), t);
  return {s.x + h / 6.0 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
          s.y + h / 6.0 * (k1.y + 2 * k2.y + 2 * k3.y + k4.y),
          s.psi + h / 6.0 * (k1.psi + 2 * k2.psi + 2 * k3.psi + k4.psi)};
}

struct LyBridge {
  bool ok = false;
  double centre_1 = 0, centre_2 = 0;  // axial distance neck → centre of sphere k [L]
  double gap = 0;                     // surface separation [L]
  double force = 0;                   // [γ L] axial force / γ
  double filling_1 = 0, filling_2 = 0;  // [rad]
};

// Profile from neck radius y0 at t = pc/γ between spheres r1, r2; `steps_per_rad` sets the
// RK4 resolution (ψ advances ≤ 1/steps_per_rad rad per step).
inline LyBridge ly_from_neck(double y0, double t, double r1, double r2,
                             double steps_per_rad = 2000.0) {
  LyBridge b;
  if (!(y0 > 0.0) || y0 >= std::min(r1, r2)) return b;
  LyState s{0.0, y0, 0.0};
  bool found1 = false, found2 = false;
  const double h = 1.0 / (steps_per_rad * (t + 1.0 / y0));
  const auto contact = [](const LyState& st, double r) { return st.y - r * std::cos(st.psi); };
  for (int it = 0; it < 10000000 && !(found1 && found2); ++it) {
    const LyState next = ly_rk4(s, t, h);
    for (int k = 0; k < 2; ++k) {
      const double r = k == 0 ? r1 : r2;
      bool& found = k == 0 ? found1 : found2;
      if (found || contact(next, r) < 0.0) continue;
      // Bisection on the sub-step that reaches the contact
      double lo = 0.0, hi = h;
      for (int j = 0; j < 60; ++j) {
        const double mid = 0.5 * (lo + hi);
        if (contact(ly_rk4(s, t, mid), r) < 0.0) lo = mid; else hi = mid;
      }
      const LyState c = ly_rk4(s, t, 0.5 * (lo + hi));
      const double centre = c.x + c.y * std::tan(c.psi);
      (k == 0 ? b.centre_1 : b.centre_2) = centre;
      // Filling angle: angle at the centre between the axis and the contact point
      (k == 0 ? b.filling_1 : b.filling_2) = std::atan2(c.y, centre - c.x);
      found = true;
    }
    s = next;
    if (s.psi >= 0.5 * std::numbers::pi) break;
  }
  if (!(found1 && found2)) return b;
  b.ok = true;
  b.gap = b.centre_1 + b.centre_2 - r1 - r2;
  b.force = 2.0 * std::numbers::pi * y0 + std::numbers::pi * y0 * y0 * t;
  return b;
}

struct LySolution {
  bool exists = false;
  double force = 0;            // [γ L]
  double neck = 0;             // [L]
  double rupture_gap = 0;      // [L] largest gap on the stable branch
};

// Stable bridge at imposed t = pc/γ and surface gap `gap` ≥ 0 by shooting on y0.
inline LySolution ly_solve(double r1, double r2, double gap, double t) {
  LySolution out;
  const double rmin = std::min(r1, r2);
  const auto gap_of = [&](double y0) {
    const LyBridge b = ly_from_neck(y0, t, r1, r2, 300.0);
    return b.ok ? b.gap : -1e300;
  };
  // Scan the neck radius for the largest gap (the turning point of the two branches)
  constexpr int kScan = 120;
  double best_y = 0, best_gap = -1e300;
  for (int i = 1; i < kScan; ++i) {
    const double y0 = rmin * i / kScan;
    const double g = gap_of(y0);
    if (g > best_gap) { best_gap = g; best_y = y0; }
  }
  // Golden section around it
  double lo = std::max(best_y - rmin / kScan, 1e-9 * rmin), hi = std::min(best_y + rmin / kScan, rmin * (1 - 1e-9));
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = hi - phi * (hi - lo), bb = lo + phi * (hi - lo);
  double ga = gap_of(a), gb = gap_of(bb);
  for (int it = 0; it < 50; ++it) {
    if (ga > gb) { hi = bb; bb = a; gb = ga; a = hi - phi * (hi - lo); ga = gap_of(a); }
    else         { lo = a; a = bb; ga = gb; bb = lo + phi * (hi - lo); gb = gap_of(bb); }
  }
  const double y_turn = 0.5 * (lo + hi);
  out.rupture_gap = gap_of(y_turn);
  if (gap > out.rupture_gap) return out;
  // Stable branch: larger neck, gap decreasing with y0; bisect gap_of(y0) = gap
  double ylo = y_turn, yhi = rmin * (1 - 1e-9);
  if (gap_of(yhi) > gap) return out;  // no stable solution inside the scanned range
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (ylo + yhi);
    if (gap_of(mid) > gap) ylo = mid; else yhi = mid;
  }
  const double y0 = 0.5 * (ylo + yhi);
  const LyBridge fine = ly_from_neck(y0, t, r1, r2, 2000.0);
  out.exists = fine.ok;
  out.neck = y0;
  out.force = fine.force;
  return out;
}

}  // namespace drilos::test
