#pragma once
// A packing as data: what `drilos-pack` writes, what `drilos-simulate` reads, what the DEM
// model is built from. Plain arrays, SI units. The HDF5 layout is in docs/formats.md §1.1.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace drilos::core {

using Vec3 = Eigen::Vector3d;

// Material ids used throughout drilos.
enum Material : std::int32_t { kMatrix = 0, kCoating = 1 };

struct PackingBond {
  std::int32_t i = 0, j = 0;     // particle indices, i < j
  double strength_factor = 1.0;  // Weibull factor X / Γ(1 + 1/k): bond σt = factor × nominal σt [-]
};

struct Packing {
  // Particles (n each)
  std::vector<Vec3> position;            // [m] sphere centres
  std::vector<double> radius;            // [m]
  std::vector<std::int32_t> material;    // kMatrix or kCoating
  std::vector<std::int32_t> aggregate;   // aggregate id, -1 for coating / loose primaries
  std::vector<std::int32_t> aggregate_class;  // per aggregate: 0 coarse, 1 fine
  // Bonds: intra-aggregate and intra-coating cohesive links (strengths relative to nominal,
  // so one packing serves a whole sweep over bond strength)
  std::vector<PackingBond> bonds;
  // Axis-aligned sample box
  Vec3 box_lo = Vec3::Zero();  // [m]
  Vec3 box_hi = Vec3::Zero();  // [m]
  // Provenance
  std::string preset;          // preset name or file
  std::uint64_t seed = 0;
  std::string description;     // free text (e.g. "matrix", "coated", "imported from x.txt")

  std::size_t size() const { return radius.size(); }
};

}  // namespace drilos::core
