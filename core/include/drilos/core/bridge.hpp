#pragma once
// Pendular liquid bridge between two spheres at imposed suction pc = p_air − p_water > 0,
// contact angle 0 (docs/physics.md §5, paper Fig. 2d, Yuan & Chareyre 2021).
//
// Two laws:
//  * laplace_young (default): the exact axisymmetric meniscus of constant mean curvature
//    pc/γ, from the first integral of the Laplace–Young equation (Orr, Scriven & Rivas 1975,
//    J. Fluid Mech. 67, 723): along the meridian, with ψ the angle of the tangent to the
//    axis, the axial force is the same through every cross-section,
//        F = 2π γ y cos ψ + π y² pc = 2π γ n + π n² pc           (n: neck radius)
//    so y(ψ) is the root of a quadratic, the filling angles follow in closed form from the
//    tangency to each sphere (y = R_k cos ψ_k), and the separation is one smooth integral
//    x_k = ∫₀^ψk y cos ψ / sqrt(cos²ψ + pc F/(π γ²)) dψ, done by 16-point Gauss–Legendre.
//    The neck radius matching the imposed separation is found on the stable branch (the
//    larger neck); the rupture distance is the largest separation of that branch.
//  * toroidal: the meridian is a circle of radius rho tangent to both spheres, pc matched at
//    the neck, pc = γ (1/rho − 1/n), force by the gorge method (Lian, Thornton & Adams 1993).
//    Within 5 % of laplace_young only for gaps below ~1/4 of the rupture distance and
//    pc R*/γ ≥ 5; it underestimates the rupture distance by up to 20 %.
// Both give F → 2π γ R* at contact for small bridges, R* = 2 R1 R2 / (R1 + R2).

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

namespace drilos::core {

enum class BridgeLaw { laplace_young, toroidal };

// One bridge at imposed suction.
struct PendularBridge {
  bool exists = false;            // false beyond the rupture distance (force 0)
  double force = 0.0;             // [N] attractive, along the line of centres
  double neck_radius = 0.0;       // [m] n
  double filling_angle_1 = 0.0;   // [rad] half-angle of the wetted cap on sphere 1
  double filling_angle_2 = 0.0;   // [rad] on sphere 2
  double rupture_distance = 0.0;  // [m] surface gap at which this pair's bridge breaks
};

// Effective radius R* = 2 r1 r2 / (r1 + r2) [m].
inline double bridge_effective_radius(double r1, double r2) { return 2.0 * r1 * r2 / (r1 + r2); }

// Bridge between spheres of radii r1, r2 [m] whose surfaces are `gap` [m] apart (gap < 0,
// overlapping spheres, counts as contact), at suction `suction` [Pa] > 0 and surface tension
// `gamma` [N/m]. Throws drilos::Error on non-positive radii, suction or gamma.
PendularBridge pendular_bridge(double r1, double r2, double gap, double suction, double gamma,
                               BridgeLaw law = BridgeLaw::laplace_young);

// Rupture distance [m] at imposed suction: largest surface gap at which a bridge exists.
double bridge_rupture_distance(double r1, double r2, double suction, double gamma,
                               BridgeLaw law = BridgeLaw::laplace_young);

// Many bridges at one suction (one pressure step): caches the rupture distance per pair of
// radii (packings have few distinct radii), so pairs beyond rupture cost one comparison, and
// the bridge at contact (gap ≤ 0: every touching or overlapping pair of those radii carries
// the same one), so a drained packing's contacts cost one Laplace–Young solve per pair of
// radii instead of one each; results bit for bit those of pendular_bridge().
class BridgeSolver {
 public:
  BridgeSolver(double suction, double gamma, BridgeLaw law = BridgeLaw::laplace_young);
  PendularBridge operator()(double r1, double r2, double gap);
  double suction() const { return suction_; }

  // Laplace–Young: gap(neck) on the stable branch, a table of brackets for the neck solve
  // (internal; in units of R*).
  static constexpr int kScan = 48;
  struct StableBranch {
    int size = 0;
    std::array<double, kScan + 1> neck{};  // increasing
    std::array<double, kScan + 1> gap{};   // decreasing
  };

 private:
  struct Entry {
    double r1, r2, rupture, neck_at_rupture;
    StableBranch stable;
    std::optional<PendularBridge> at_contact;  // the bridge at gap ≤ 0 (R* units), once solved
  };
  Entry& entry(double r1, double r2);
  double suction_, gamma_;
  BridgeLaw law_;
  std::vector<Entry> cache_;
};

}  // namespace drilos::core
