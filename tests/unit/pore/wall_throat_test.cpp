// Entry radius of a wall throat: two spheres touching a flat wall and each other. The exact
// MS-P meniscus (contact angle 0, the wall a perfectly wetted flat solid) is constructed here
// independently of the network code: the non-wetting region of the facet plane is bounded by
// the wall segment, three meniscus arcs of radius r (each tangent to two of the three solids)
// and two sphere arcs; its area (Green's theorem along that boundary) and its boundary
// lengths give the balance pc A_NW = γ (L_NW + L_NS) with pc = γ / r, solved by bisection.
// The network's wall facet, built from the packing with the wall as the box face, is then
// compared with it under both WallThroatRadius settings.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

#include <Eigen/Dense>

#include "../../support/random_packing.hpp"
#include "drilos/base/error.hpp"
#include "drilos/core/pore_network.hpp"

using namespace drilos::core;

namespace {
using P2 = Eigen::Vector2d;

double cross(const P2& a, const P2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Two circles (radii R1, R2) resting on the line y = 0 and touching each other:
// C1 = (0, R1), C2 = (2 √(R1 R2), R2).
struct SpherePairOnPlane {
  double R1, R2;
  P2 c1() const { return {0.0, R1}; }
  P2 c2() const { return {2.0 * std::sqrt(R1 * R2), R2}; }
};

struct Meniscus {
  double area;      // A_NW [m²]
  double l_nw;      // meniscus arcs [m]
  double l_ns;      // sphere arcs + wall segment [m]
};

// Arc of the circle (centre c, radius rho) from p to q, signed angle dphi (> 0 counter-
// clockwise): its share ½ ∮ (x dy − y dx) of the enclosed area.
double arc_area(const P2& c, double rho, const P2& p, const P2& q, double dphi) {
  return 0.5 * (c.x() * (q.y() - p.y()) - c.y() * (q.x() - p.x()) + rho * rho * dphi);
}

// Non-wetting region at meniscus radius r, boundary walked counter-clockwise:
// wall W1 → W2, meniscus (sphere 2, wall), sphere 2, meniscus (1, 2), sphere 1, meniscus
// (sphere 1, wall). The region lies inside the meniscus circles (counter-clockwise arcs) and
// outside the spheres (clockwise arcs). nullopt once the corner menisci meet (no region).
std::optional<Meniscus> meniscus_at(const SpherePairOnPlane& g, double r) {
  const P2 C1 = g.c1(), C2 = g.c2();
  // Wall corners: centre at height r and at R + r from the sphere centre
  const P2 O1(C1.x() + 2.0 * std::sqrt(g.R1 * r), r);
  const P2 O2(C2.x() - 2.0 * std::sqrt(g.R2 * r), r);
  // Sphere–sphere corner: |O3 − C1| = R1 + r, |O3 − C2| = R2 + r, on the wall side of C1C2
  const double a = g.R1 + r, b = g.R2 + r, d = (C2 - C1).norm();
  const P2 e = (C2 - C1) / d;
  const P2 n(e.y(), -e.x());  // unit normal of C1C2 pointing down, towards the wall
  const double along = (a * a - b * b + d * d) / (2.0 * d);
  const double h2 = a * a - along * along;
  if (!(h2 > 0.0)) return std::nullopt;
  const P2 O3 = C1 + along * e + std::sqrt(h2) * n;
  // Tangent points
  const P2 W1(O1.x(), 0.0), W2(O2.x(), 0.0);
  const P2 S1w = C1 + g.R1 * (O1 - C1) / a, S2w = C2 + g.R2 * (O2 - C2) / b;
  const P2 S13 = C1 + g.R1 * (O3 - C1) / a, S23 = C2 + g.R2 * (O3 - C2) / b;
  auto angle = [](const P2& u, const P2& v) { return std::atan2(std::abs(cross(u, v)), u.dot(v)); };
  // Orientation checks: each arc must turn the right way (else the menisci overlap)
  const bool ok = W2.x() > W1.x() && cross(W2 - O2, S2w - O2) > 0.0 && cross(S2w - C2, S23 - C2) < 0.0 &&
                  cross(S23 - O3, S13 - O3) > 0.0 && cross(S13 - C1, S1w - C1) < 0.0 &&
                  cross(S1w - O1, W1 - O1) > 0.0;
  if (!ok) return std::nullopt;
  const double t_o2 = angle(W2 - O2, S2w - O2), t_2 = angle(S2w - C2, S23 - C2);
  const double t_o3 = angle(S23 - O3, S13 - O3), t_1 = angle(S13 - C1, S1w - C1);
  const double t_o1 = angle(S1w - O1, W1 - O1);
  Meniscus m{};
  m.area = 0.5 * cross(W1, W2) + arc_area(O2, r, W2, S2w, t_o2) + arc_area(C2, g.R2, S2w, S23, -t_2) +
           arc_area(O3, r, S23, S13, t_o3) + arc_area(C1, g.R1, S13, S1w, -t_1) + arc_area(O1, r, S1w, W1, t_o1);
  m.l_nw = r * (t_o1 + t_o2 + t_o3);
  m.l_ns = g.R1 * t_1 + g.R2 * t_2 + (W2.x() - W1.x());
  return m;
}

// MS-P entry radius: root of L_NW + L_NS − A_NW / r (< 0 for small r, where the pressure
// work wins; > 0 when the menisci are about to meet), by bisection to 1e-15 relative.
double exact_entry_radius(const SpherePairOnPlane& g) {
  const double scale = std::min(g.R1, g.R2);
  // Largest r with a region (the region exists for all smaller r)
  // (below ~1e-7 of the radius the orientation tests of the narrow cusp lose their digits)
  double lo = 1e-7 * scale, hi = scale;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (meniscus_at(g, mid) ? lo : hi) = mid;
  }
  const double r_top = lo;
  auto f = [&](double r) {
    const Meniscus m = *meniscus_at(g, r);
    return m.l_nw + m.l_ns - m.area / r;
  };
  double a = 1e-7 * scale, b = r_top;
  EXPECT_LT(f(a), 0.0);
  EXPECT_GT(f(b), 0.0);
  for (int it = 0; it < 200 && b - a > 1e-15 * scale; ++it) {
    const double mid = 0.5 * (a + b);
    (f(mid) < 0.0 ? a : b) = mid;
  }
  return 0.5 * (a + b);
}

// The pair on the zmin face of a box, aligned with x; the network's throat (0, 1, zmin).
struct WallFacet {
  double inscribed, entry;
};
WallFacet network_wall_facet(const SpherePairOnPlane& g, WallThroatRadius mode) {
  const double L = 6.0 * (g.R1 + g.R2);
  const double half = std::sqrt(g.R1 * g.R2);
  const std::vector<Vec3> pos = {Vec3(0.5 * L - half, 0.5 * L, g.R1), Vec3(0.5 * L + half, 0.5 * L, g.R2)};
  PoreNetworkSettings s;
  s.wall_throat_radius = mode;
  const PoreNetwork net = build_pore_network(pos, {g.R1, g.R2}, Vec3::Zero(), Vec3::Constant(L), s);
  for (std::int32_t t = 0; t < net.n_throats(); ++t) {
    const auto& v = net.throat_vertex[t];
    int spheres = 0, floor = 0;
    for (const auto id : v) {
      spheres += id == 0 || id == 1;
      floor += id == face_vertex_id(kFaceZmin);
    }
    if (spheres == 2 && floor == 1) return {net.throat_radius[t], net.throat_entry_radius[t]};
  }
  ADD_FAILURE() << "no throat (sphere 0, sphere 1, zmin) in the network";
  return {0.0, 0.0};
}
}  // namespace

// The construction itself, on a case worked by hand: as r → 0 the non-wetting region fills
// the whole void of the facet, the curvilinear triangle between the two touching circles and
// the line, of area 2√(R1R2)·(R1+R2)/2 − the two circle sectors it cuts off (trapezoid C1 C2
// and their feet, minus the sectors of angles at C1 and C2 that sum to π).
TEST(WallThroatEntryRadius, IndependentMeniscusConstructionFillsTheVoidAsTheRadiusVanishes) {
  for (const double ratio : {1.0, 0.6}) {
    const SpherePairOnPlane g{50e-6, ratio * 50e-6};
    const double D = 2.0 * std::sqrt(g.R1 * g.R2);
    const double phi1 = std::atan2(D, g.R1 - g.R2);  // angle at C1 between down and C1→C2
    const double phi2 = std::numbers::pi - phi1;
    const double void_area = 0.5 * D * (g.R1 + g.R2) - 0.5 * g.R1 * g.R1 * phi1 - 0.5 * g.R2 * g.R2 * phi2;
    const double r = 1e-8 * g.R1;
    const auto m = meniscus_at(g, r);
    ASSERT_TRUE(m);
    EXPECT_NEAR(m->area / void_area, 1.0, 1e-5) << "ratio " << ratio;
    // Perimeter of the void: two arcs and the wall segment D, less what the three cusps
    // hide (arcs of length ~ √(R r) each)
    EXPECT_NEAR(m->l_ns / (g.R1 * phi1 + g.R2 * phi2 + D), 1.0, 10.0 * std::sqrt(r / g.R2)) << "ratio " << ratio;
    EXPECT_LT(m->l_ns, g.R1 * phi1 + g.R2 * phi2 + D);
  }
}

// Which wall-throat radius is right for a flat wall: the network's MS-P radius of the wall
// facet (the wall a circle 1e4 × the facet size in the facet plane) agrees with the exact
// flat-wall meniscus to 1e-6; the inscribed circle (YADE), tangent to the three solids, is
// 1.71–1.74 × larger (R2/R1 = 0.25–1), i.e. it lets air in at 0.57–0.58 × the meniscus entry pressure.
TEST(WallThroatEntryRadius, MspSettingMatchesTheExactFlatWallMeniscusAndInscribedDoesNot) {
  for (const double ratio : {1.0, 0.6, 0.25}) {
    const SpherePairOnPlane g{50e-6, ratio * 50e-6};
    const double exact = exact_entry_radius(g);
    const auto msp = network_wall_facet(g, WallThroatRadius::ms_p);
    const auto ins = network_wall_facet(g, WallThroatRadius::inscribed);
    // Inscribed circle of two touching circles on a line (Descartes): 1/√ρ = 1/√R1 + 1/√R2
    const double descartes = 1.0 / std::pow(1.0 / std::sqrt(g.R1) + 1.0 / std::sqrt(g.R2), 2);
    // (1e-5: the wall circle's sagitta where the inscribed circle of an unequal pair touches it)
    EXPECT_NEAR(msp.inscribed / descartes, 1.0, 1e-5) << "ratio " << ratio;
    EXPECT_NEAR(msp.entry / exact, 1.0, 1e-6) << "ratio " << ratio;
    EXPECT_EQ(ins.inscribed, msp.inscribed);
    EXPECT_EQ(ins.entry, ins.inscribed);
    EXPECT_GT(ins.entry / exact, 1.5) << "ratio " << ratio;
    std::printf("R2/R1 %.2f: exact MS-P r/R1 %.6f, network ms_p %.6f (rel. %.1e), inscribed %.6f (x %.3f)\n", ratio,
                exact / g.R1, msp.entry / g.R1, msp.entry / exact - 1.0, ins.entry / g.R1, ins.entry / exact);
  }
}

// A second route to the same limit: the three-sphere MS-P of pore_geometry (checked against
// Princen's 11.32 γ/R elsewhere) with the wall replaced by a third sphere of growing radius
// Rw tangent to both spheres from below converges to the exact flat-wall radius of the
// construction above, at first order in 1/Rw.
TEST(WallThroatEntryRadius, ThreeSphereMspConvergesToTheFlatWallMeniscusAsTheThirdSphereGrows) {
  const SpherePairOnPlane g{50e-6, 30e-6};
  const double exact = exact_entry_radius(g);
  const P2 C1 = g.c1(), C2 = g.c2();
  double previous_error = 0.0;
  for (const double factor : {1e2, 1e3, 1e4}) {
    // Circle of radius Rw tangent to both spheres from below: centre (x, −Rw + δ) found by
    // |centre − Ci| = Ri + Rw, i = 1, 2
    const double Rw = factor * (g.R1 + g.R2);
    double x = 0.5 * (C1.x() + C2.x()), y = -Rw;
    for (int it = 0; it < 100; ++it) {  // Newton on the two tangency conditions
      const P2 c(x, y);
      const Eigen::Vector2d F((c - C1).norm() - g.R1 - Rw, (c - C2).norm() - g.R2 - Rw);
      Eigen::Matrix2d J;
      J.row(0) = ((c - C1) / (c - C1).norm()).transpose();
      J.row(1) = ((c - C2) / (c - C2).norm()).transpose();
      const Eigen::Vector2d step = J.partialPivLu().solve(F);
      x -= step.x();
      y -= step.y();
      if (step.norm() < 1e-18 * Rw) break;
    }
    const std::array<Vec3, 3> c = {Vec3(C1.x(), C1.y(), 0), Vec3(C2.x(), C2.y(), 0), Vec3(x, y, 0)};
    const double re = pore_geometry::msp_entry_radius(c, {g.R1, g.R2, Rw});
    const double error = std::abs(re / exact - 1.0);
    if (previous_error > 0.0) {
      EXPECT_LT(error, 0.2 * previous_error) << "factor " << factor;
    }
    previous_error = error;
  }
  EXPECT_LT(previous_error, 1e-4);
}

// On a random packing the setting touches exactly the throats with a face vertex: their
// entry radius becomes the inscribed radius, every other radius stays bit for bit, and the
// wall throats' MS-P radii lie below their inscribed ones (so "inscribed" opens the walls).
TEST(WallThroatEntryRadius, InscribedSettingChangesOnlyTheWallThroats) {
  const auto pk = drilos::test::rsa_packing(300, 40e-6, 120e-6, 0.30, 11, 1);
  PoreNetworkSettings yade;
  yade.wall_throat_radius = WallThroatRadius::inscribed;
  const PoreNetwork a = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi);
  const PoreNetwork b = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi, yade);
  ASSERT_EQ(a.n_throats(), b.n_throats());
  EXPECT_EQ(a.throat_radius, b.throat_radius);
  EXPECT_EQ(a.pore_radius, b.pore_radius);
  int n_wall = 0, n_below = 0;
  for (std::int32_t t = 0; t < a.n_throats(); ++t) {
    const auto& v = a.throat_vertex[t];
    if (is_face_vertex(v[0]) || is_face_vertex(v[1]) || is_face_vertex(v[2])) {
      ++n_wall;
      EXPECT_EQ(b.throat_entry_radius[t], a.throat_radius[t]);
      EXPECT_LE(a.throat_entry_radius[t], a.throat_radius[t]);
      n_below += a.throat_entry_radius[t] < a.throat_radius[t];
    } else {
      EXPECT_EQ(b.throat_entry_radius[t], a.throat_entry_radius[t]);
    }
  }
  EXPECT_GT(n_wall, 100);
  EXPECT_GT(n_below, n_wall / 2);  // (the others are wide open: there MS-P gives the inscribed radius too)
}

TEST(WallThroatEntryRadius, UnknownSettingIsRejected) {
  PoreNetworkSettings s;
  s.wall_throat_radius = static_cast<WallThroatRadius>(7);
  try {
    build_pore_network({Vec3(0.5, 0.5, 0.5)}, {0.1}, Vec3::Zero(), Vec3::Ones(), s);
    ADD_FAILURE() << "no error";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("wall_throat_radius"), std::string::npos) << e.what();
  }
}
