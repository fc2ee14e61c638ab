#pragma once
// Packing generation (docs/physics.md §1, seed paper §2.1) and packing files.
//
//   auto doc = drilos::ConfigFile::load(resolve_preset("demo"));
//   PackingSettings s = read_packing_settings(doc.table("packing"));
//   doc.finish();                                   // the caller rejects unknown keys
//   Packing matrix = generate_matrix(s);
//   Packing coated = generate_coated(s, matrix);
//   write_packing_h5("out/packing.h5", matrix);
//
// Geometry: z is vertical; every generated packing has box_lo = (0, 0, 0). The coated
// sample is the matrix crop lifted by the coating thickness, with the coating slab below it
// (z in [0, thickness]): the bottom face is the one in contact with the wet sand.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "drilos/core/packing_data.hpp"

namespace drilos {
class ConfigTable;
}

namespace drilos::core {

// One aggregate class: a template cluster of `n_primaries` primaries compacted inside a
// spherical shell of diameter `diameter`, and `n_sites` copies of it in the full box.
struct AggregateClassSettings {
  double diameter = 1.0e-3;          // [m] shell (aggregate) diameter
  double primary_diameter = 52e-6;   // [m] diameter of its primaries
  std::int64_t n_primaries = 3600;   // [-] primaries per aggregate
  std::int64_t n_sites = 683;        // [-] aggregates in the full (uncropped) box
};

// The coating slab of the coated sample: fine primaries, one material, bonded throughout.
struct CoatingSettings {
  bool enabled = true;               // generate packing_coated at all
  double thickness = 0.25e-3;        // [m] slab thickness (z); lateral size = the matrix crop
  double primary_diameter = 15e-6;   // [m]
  double porosity = 0.33;            // [-] target porosity of the slab (paper Table 1)
  // Bond the slab to the matrix it lies against: matrix and coating grains within the bond
  // gap are bonded (strength: the weaker material's). A burrow-wall coating grows on the
  // matrix and is cemented to it (paper §2.4: it was split off with a chisel along the
  // interface); without these bonds the cut aggregates rest loosely on the slab and the
  // interface layer is the most compliant part of the coated sample (docs/boundary-study.md).
  bool bond_interface = true;
  // Fill the relief of the matrix's bottom surface: the cut aggregates leave valleys above
  // the slab's plane (up to one matrix grain diameter deep), which get coating primaries at
  // the slab's porosity, relaxed against the matrix held fixed. A coating grown on the
  // burrow wall fills that relief; a flat slab touches the cut aggregates at a few points
  // only (40 interface bonds on the demo packing, docs/boundary-study.md § 3).
  bool conform = true;
};

// Numerics of the geometric compaction (overlap relaxation); not physics.
struct CompactionSettings {
  double overlap_tolerance = 5e-3;   // [-] relaxed when max overlap < this × smaller radius
  double final_overlap_tolerance = 1e-4;  // [-] the same for the final matrix relaxation: the
                                          // unbonded (inter-aggregate) overlaps left to the DEM
  std::int64_t max_sweeps = 300;     // [-] relaxation sweeps per compression step
  double max_strain_step = 0.01;     // [-] largest linear compression per step
  double porosity_tolerance = 0.002; // [-] |porosity - target| accepted at the end
};

struct PackingSettings {
  std::string preset = "custom";     // name or file it was read from (provenance)
  std::uint64_t seed = 1;            // [-] every random choice derives from it
  AggregateClassSettings coarse{};   // class 0
  AggregateClassSettings fine{.diameter = 0.4e-3, .primary_diameter = 30e-6,
                              .n_primaries = 1260, .n_sites = 3590};  // class 1
  double porosity = 0.42;            // [-] target matrix porosity in the cropped box
  double crop_fraction = 0.5;        // [-] crop edge / compressed box edge (paper 5 of 10 mm)
  double bond_gap = 0.1;             // [-] bond if distance - (R1 + R2) <= bond_gap × min(R1, R2)
  double weibull_shape = 1.5;        // [-] k of the bond strength factors (Barbosa 2022b)
  CoatingSettings coating{};
  CompactionSettings compaction{};
};

// Reads the keys of a [packing] table (missing keys keep their defaults); mistyped or
// out-of-range values throw drilos::Error naming the file and key. Unknown keys are left
// for the caller's ConfigFile::finish().
PackingSettings read_packing_settings(const ConfigTable& packing);
// The settings as a [packing] TOML table (stored in every packing file as provenance).
std::string packing_settings_toml(const PackingSettings& s);

// Preset lookup: a path to an existing file (or anything with '/' or ending in ".toml") is
// used as is; otherwise <data>/presets/<name>.toml, <data> being the first of
// $DRILOS_DATA_DIR, the source tree's data/ and data/ or share/drilos/data near the
// executable that holds it. Throws naming every place tried.
std::filesystem::path resolve_preset(const std::string& name_or_path);
std::filesystem::path data_dir();  // the first existing data directory, as above

// Generation. Deterministic: depends only on the settings (seed included), not on the
// number of OpenMP threads.
Packing generate_matrix(const PackingSettings& s);
// The coated sample: `matrix` (as returned by generate_matrix) lifted by the coating
// thickness, on top of a freshly generated coating slab.
Packing generate_coated(const PackingSettings& s, const Packing& matrix);

// Relabels the particles in spatial order, the packing itself unchanged: whole aggregates
// (single grains for the others) by layers of one aggregate diameter from the top down, within
// a layer along a 2-D Morton curve; an aggregate's primaries keep their relative order. Bonds
// follow their particles (i < j) and are sorted by (i, j). Neighbours then lie close in
// memory, and the DEM's threads own contiguous layers (step_loop.cpp). generate_matrix and
// generate_coated (the slab, which continues the matrix's layers downwards) call it.
void sort_spatially(Packing& p);

// Bonds between every pair of the same aggregate (aggregate >= 0) or both of the coating
// that touch or lie within the detection gap; Weibull factors X / Γ(1 + 1/k) from `seed`.
// Replaces p.bonds. Pairs of different aggregates, or matrix-coating pairs, never bond.
void detect_bonds(Packing& p, double bond_gap, double weibull_shape, std::uint64_t seed);

// Counts and porosities. The coating region is z in [box_lo.z, top of the highest coating
// sphere]; the matrix region is the rest of the box. Porosity = 1 - Σ (sphere ∩ region
// volume) / region volume.
struct PackingSummary {
  std::size_t n_particles = 0;
  std::size_t n_particles_matrix = 0, n_particles_coating = 0;
  std::size_t n_bonds_matrix = 0, n_bonds_coating = 0;
  std::size_t n_bonds_across = 0;    // bonds joining a matrix and a coating sphere (0 if generated)
  std::size_t n_unbonded_matrix = 0, n_unbonded_coating = 0;  // particles with no bond
  std::size_t n_aggregates_coarse = 0, n_aggregates_fine = 0;  // with >= 1 primary
  double porosity_matrix = 0.0;      // [-]
  double porosity_coating = 0.0;     // [-] NaN without coating
  double coating_top = 0.0;          // [m] z of the matrix-coating interface (box_lo.z if none)
  Vec3 box_size = Vec3::Zero();      // [m]
  double mean_bonds_per_particle = 0.0;  // [-] 2 n_bonds / n_particles
  double max_unbonded_overlap = 0.0;     // [-] largest overlap of an unbonded pair / smaller radius
};
PackingSummary summarize(const Packing& p);
std::string format_summary(const PackingSummary& s);  // human-readable, several lines

// Volume of a sphere inside an axis-aligned box [m^3] (exact when wholly inside or outside,
// quadrature otherwise).
double sphere_box_volume(const Vec3& centre, double radius, const Vec3& lo, const Vec3& hi);

// HDF5 packing file (layout in docs/formats.md §1.1). Writing is atomic (temporary + rename).
void write_packing_h5(const std::filesystem::path& path, const Packing& p,
                      const std::string& settings_toml = "");
// Throws drilos::Error naming the file and the missing or malformed dataset.
Packing read_packing_h5(const std::filesystem::path& path);

// Plain text "x y z r [material [aggregate]]" per line [m]; '#' starts a comment; commas
// or whitespace separate. Without `box`, the box is the bounding box of the spheres.
// aggregate: an id ≥ 0 grouping spheres into an aggregate (class coarse), -1 for none.
// Malformed line, negative or zero radius, unknown material → error naming file and line.
Packing read_packing_text(const std::filesystem::path& path,
                          std::optional<std::pair<Vec3, Vec3>> box = std::nullopt);
void write_packing_text(const std::filesystem::path& path, const Packing& p);  // atomic

}  // namespace drilos::core
