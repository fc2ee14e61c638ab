#pragma once
// Internal geometry of pores and throats: planar circle problems (inscribed circle, MS-P
// entry radius), inscribed sphere against spheres and planes, solid angles. Plain Eigen.
#include <array>

#include "drilos/core/pore_network.hpp"

namespace drilos::core::pore_detail {

// A plane n·x = offset with unit normal n pointing into the void (the box interior).
struct Plane {
  Vec3 n;
  double offset;
  double height(const Vec3& x) const { return n.dot(x) - offset; }
};

// Throat inscribed radius and MS-P entry radius of one facet with three circles.
struct ThroatRadii {
  double inscribed = 0.0;  // [m]
  double entry = 0.0;      // [m]
};
ThroatRadii throat_radii(const std::array<Vec3, 3>& c, const std::array<double, 3>& r,
                         double rel_tolerance, int max_iterations);

// Inscribed sphere tangent to n_spheres spheres (≥ 1) and 4 − n_spheres planes:
// |x − c_i| = r_i + ρ and plane_j.height(x) = ρ. Smallest positive ρ, 0 if none.
double inscribed_sphere(const Vec3* c, const double* r, int n_spheres, const Plane* planes,
                        Vec3* centre);

// Area of the lens shared by two discs of radii a, b at distance d [m²] (0 if disjoint).
double lens_area(double d, double a, double b);

// Angle between two vectors [rad], robust (atan2 of cross and dot).
double angle_between(const Vec3& u, const Vec3& v);

}  // namespace drilos::core::pore_detail
