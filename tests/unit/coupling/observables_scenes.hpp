#pragma once
// Scenes shared by the observables tests and benchmark: small pore networks that own their
// arrays (FlowGraph views them) and random sphere sets.
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "drilos/base/random.hpp"
#include "drilos/core/observables.hpp"

namespace drilos::core::scenes {

// A pore network owning its arrays; graph() gives the FlowGraph view
struct TestNet {
  std::vector<Vec3> centre;
  std::vector<std::uint8_t> faces;
  std::vector<std::array<std::int32_t, 2>> throat_pores;
  std::vector<double> radius, area;
  int add_pore(const Vec3& c, std::uint8_t f = 0) {
    centre.push_back(c);
    faces.push_back(f);
    return static_cast<int>(centre.size()) - 1;
  }
  void add_throat(int i, int j, double r) {
    throat_pores.push_back({i, j});
    radius.push_back(r);
    area.push_back(std::numbers::pi * r * r);
  }
  FlowGraph graph() const {
    return FlowGraph{.pore_centre = centre, .pore_volume = {}, .pore_faces = faces,
                     .throat_pores = throat_pores, .throat_radius = radius, .throat_area = area};
  }
};

// Face bits of a point within tol of the box faces
inline std::uint8_t faces_of(const Vec3& c, const Vec3& lo, const Vec3& hi, double tol = 1e-12) {
  std::uint8_t f = 0;
  for (int a = 0; a < 3; ++a) {
    if (c[a] <= lo[a] + tol) f |= face_bit(box_face(a, 0));
    if (c[a] >= hi[a] - tol) f |= face_bit(box_face(a, 1));
  }
  return f;
}

// n³ pores on a cubic lattice of spacing a (box [0, (n−1) a]³), nearest-neighbour throats.
// jitter > 0 moves interior pores by up to jitter × a; radius_decades > 0 draws radii
// log-uniformly over that many decades below r (seeded).
inline TestNet cubic_lattice(int n, double a, double r, double jitter = 0.0,
                             double radius_decades = 0.0, std::uint64_t seed = 1) {
  TestNet net;
  drilos::Rng rng(seed);
  const Vec3 lo = Vec3::Zero(), hi = Vec3::Constant((n - 1) * a);
  auto id = [n](int i, int j, int k) { return (k * n + j) * n + i; };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        Vec3 c(i * a, j * a, k * a);
        const std::uint8_t f = faces_of(c, lo, hi);
        if (jitter > 0.0 && f == 0)
          c += jitter * a * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        net.add_pore(c, f);
      }
  auto radius = [&]() { return radius_decades > 0.0 ? r * std::pow(10.0, -radius_decades * rng.uniform()) : r; };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        if (i + 1 < n) net.add_throat(id(i, j, k), id(i + 1, j, k), radius());
        if (j + 1 < n) net.add_throat(id(i, j, k), id(i, j + 1, k), radius());
        if (k + 1 < n) net.add_throat(id(i, j, k), id(i, j, k + 1), radius());
      }
  return net;
}

// n spheres of radius r ± 20 % at uniform random centres in [lo, hi] (overlaps allowed);
// aggregate = index of the cube of side `aggregate_size` [m] holding the centre (compact
// aggregates, as after packing)
struct SphereSet {
  std::vector<Vec3> position;
  std::vector<double> radius;
  std::vector<std::int32_t> aggregate, material;
};
inline SphereSet random_spheres(int n, double r, const Vec3& lo, const Vec3& hi,
                                double aggregate_size, std::uint64_t seed = 3) {
  SphereSet s;
  drilos::Rng rng(seed);
  for (int k = 0; k < n; ++k) {
    s.position.emplace_back(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()),
                            rng.uniform(lo.z(), hi.z()));
    s.radius.push_back(r * rng.uniform(0.8, 1.2));
    const Vec3 q = (s.position.back() - lo) / aggregate_size;
    const int nc = static_cast<int>(std::ceil((hi - lo).maxCoeff() / aggregate_size));
    s.aggregate.push_back(static_cast<std::int32_t>(std::floor(q.x())) +
                          nc * (static_cast<std::int32_t>(std::floor(q.y())) +
                                nc * static_cast<std::int32_t>(std::floor(q.z()))));
    s.material.push_back(0);
  }
  return s;
}

}  // namespace drilos::core::scenes
