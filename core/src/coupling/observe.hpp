#pragma once
// The coupling's door to the flow and laser observables of core/include/drilos/core/
// observables.hpp: plain arrays in, numbers out, with the observables' workspaces kept
// across pressure steps (Observer).
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include <Eigen/Core>

#include "drilos/core/pore_network.hpp"

namespace drilos::core::observe {

using Vec3 = Eigen::Vector3d;

struct Particles {
  std::span<const Vec3> position;         // [m]
  std::span<const double> radius;         // [m]
  std::span<const std::int32_t> aggregate;
  std::span<const std::int32_t> material;
  // Optional: 1 for the grains the laser can see as the sample's surface (those touching
  // another grain or a wall); empty = all. A grain in free flight (knocked loose and not yet
  // landed) is not the sample's surface.
  std::span<const std::uint8_t> surface;
};

// Pore graph as plain arrays; face bits: bit (2 axis + side), side 0 low, 1 high.
struct Pores {
  std::span<const Vec3> centre;             // [m]
  std::span<const double> volume;           // [m³]
  std::span<const std::uint8_t> faces;      // face bitmask
  std::span<const std::array<std::int32_t, 2>> throat_pores;  // the two pores of each throat
  std::span<const double> throat_radius;    // [m]
  std::span<const double> throat_area;      // [m²]
  std::span<const std::uint8_t> water;      // 1 = water-filled
};

struct Settings {
  bool permeability = true, tortuosity = true, section = true;
  double section_pixel = 3e-6;  // [m]
  double section_z = 0.0;       // [m] fixed section height
  double particle_density = 2640.0;  // [kg m⁻³]
  double top_height = 0.0;  // [m] the sample's top surface (porosity below it)
};

struct Result {
  double porosity = 0.0;      // [-] below the current height
  double permeability = 0.0;  // [m²] vertical, water-filled network (NaN if off)
  double tortuosity = 0.0;    // [-] (NaN if off or no path)
  double section_inter_area = 0.0;  // [m²] (NaN if off)
};

class Observer {
 public:
  Observer();
  ~Observer();
  Observer(const Observer&) = delete;
  Observer& operator=(const Observer&) = delete;
  // Laser-line mean height of the top surface [m]: the mean over the points of n_lines
  // parallel lines along x (1: the centre line; else at the centres of n_lines equal strips
  // in y) that hit a grain.
  double height(const Particles& p, const Vec3& box_lo, const Vec3& box_hi, int n_points, int n_lines = 1);
  Result observe(const Particles& p, const Pores& pores, const Vec3& box_lo, const Vec3& box_hi,
                 const Settings& s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Throat classes P1..P4 (counts) of the seed paper's Fig. 6.
std::array<std::int64_t, 4> throat_classes(std::span<const double> throat_radius);

// View of a pore network with its phases (kWater = 1 water-filled).
Pores pores_of(const PoreNetwork& net, const std::vector<std::uint8_t>& phase);

// ParaView frame of particles and pores (.vtp); throws when the observables module is absent.
void write_frames(const std::string& particles_path, const std::string& pores_path,
                  const Particles& p, std::span<const Vec3> displacement,
                  std::span<const Vec3> force, std::span<const std::int32_t> broken_bonds,
                  const Pores& pores);

}  // namespace drilos::core::observe
