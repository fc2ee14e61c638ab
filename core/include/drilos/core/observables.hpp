#pragma once
// Observables of a drainage run (docs/physics.md §6; paper §2.6–2.7, §3.1, §3.3, Figs. 6,
// 8–10), computed once per pressure step from plain arrays: sphere centres and radii, crack
// records, and a minimal pore graph (FlowGraph below) that any pore network maps onto in a
// few lines.
// SI units everywhere. Functions that run every pressure step take a caller-owned
// workspace so that repeated calls do not allocate once the buffers have grown.
#include <array>
#include <cassert>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "drilos/core/pore_network.hpp"

namespace drilos::core {

using Vec3 = Eigen::Vector3d;

// =======================================================================================
// 1. Laser-line height and vertical strain (docs/physics.md §6, paper §2.5)
// =======================================================================================
struct LaserLineSettings {
  int n_points = 640;       // points on the line (the experiment's laser: 640)
  int axis = 0;             // direction of the line: 0 = x, 1 = y (vertical is z)
  double offset = std::numeric_limits<double>::quiet_NaN();
                            // [m] coordinate of the line on the other horizontal axis;
                            //     NaN = centre of the box
  double margin = 0.0;      // [m] distance kept from each lateral wall at the line's ends
  bool misses_see_floor = false;  // a point that hits no sphere: false = left out of the
                                  // mean; true = counts with the box floor height
  bool allow_empty = false;  // a line that hits no sphere: false = drilos::Error; true = n_hits
                            // 0 and mean_height NaN (one of several parallel lines)
};

struct LaserLine {
  std::vector<double> coord;   // [m] point coordinate along the line (n_points)
  std::vector<double> height;  // [m] surface height z at each point; NaN where no sphere
  double mean_height = 0.0;    // [m] h = mean over the points that count
  int n_hits = 0;              // points that hit a sphere
};

// Height profile of the top surface seen from above along a line: at point (x, y0) the
// height is max over spheres with (x − xc)² + (y0 − yc)² < r² of zc + √(r² − dx² − dy²).
// O(n_spheres + points covered). `line` is reused (no allocation after the first call).
// Throws drilos::Error when no point of the line hits a sphere.
void laser_line(std::span<const Vec3> position, std::span<const double> radius,
                const Vec3& box_lo, const Vec3& box_hi, const LaserLineSettings& settings,
                LaserLine& line);

// Whole-surface height of the top face, as a profile laser swept over the whole face would
// see it: an n × n grid of vertical rays at the centres of equal cells covering the central
// `fraction` of the box's x and y widths; each ray reads the highest cap zc + √(r² − d²) of
// the grains it meets (d its horizontal distance to the centre), among those with mask 1
// (empty mask: all). A ray that meets no grain looks through a hole down to the floor and
// reads box_lo.z. O(n_grains + rays covered); `grid` is reused.
struct SurfaceGridSettings {
  int n = 48;              // rays per side [-]
  double fraction = 0.6;   // central fraction of each horizontal width covered, in (0, 1] [-]
};
struct SurfaceGrid {
  std::vector<double> height;  // [m] n × n, row-major in (y, x)
  int n_hits = 0;              // rays that met a grain
  double mean_height = 0.0;    // [m] mean over all rays
};
void surface_grid(std::span<const Vec3> position, std::span<const double> radius,
                  std::span<const std::uint8_t> mask, const Vec3& box_lo, const Vec3& box_hi,
                  const SurfaceGridSettings& settings, SurfaceGrid& grid);

// Layers of a coated sample, from particle centres (material 1 = coating, 0 = matrix), above
// the floor z = floor_z [m]:
//   slab       2 × (mean centre height of the coating grains − floor): exact for a uniform
//              layer resting on the floor;
//   interface  from the slab top to the mean centre height of the interface grains (the
//              matrix grains marked by interface_layer());
//   matrix     from there to the top surface height `top` [m].
// NaN heights when a class of grains is missing.
struct LayerHeights {
  double slab = 0.0, interface = 0.0, matrix = 0.0;  // [m]
};
LayerHeights layer_heights(std::span<const Vec3> position, std::span<const std::int32_t> material,
                           std::span<const std::uint8_t> interface, double floor_z, double top);
// Interface layer: the matrix grains whose lowest point (zc − r) lies less than one largest
// matrix grain diameter above the slab top (2 × mean coating centre height above the floor).
// Empty when the packing has no coating grain.
std::vector<std::uint8_t> interface_layer(std::span<const Vec3> position, std::span<const double> radius,
                                          std::span<const std::int32_t> material, double floor_z);

// Engineering strain with shrinkage positive: e = (h0 − h) / h0   [-]
inline double engineering_strain(double h, double h0) { return (h0 - h) / h0; }
// True (logarithmic) strain, seed Eq. 7: ε = ln(1 + e) with the signed engineering strain
// e = (h − h0)/h0, sign flipped so that shrinkage is positive: ε = −ln(1 + e) = ln(h0/h) [-].
// The same definition as calib::true_strain, so simulated and measured curves compare.
inline double true_strain(double h, double h0) { return -std::log1p((h - h0) / h0); }

// =======================================================================================
// 2. Porosity and bulk density of a box with the spheres clipped at its faces
// =======================================================================================
struct PorosityResult {
  double box_volume = 0.0;    // [m³]
  double solid_volume = 0.0;  // [m³] Σ sphere volume inside the box (overlaps neglected)
  double porosity = 0.0;      // [-] 1 − solid / box
  double bulk_density = 0.0;  // [kg m⁻³] particle density × (1 − porosity)
};

// Volume of the part of a sphere (centre c, radius r) inside the box [lo, hi] [m³].
// Sphere crossing no face or one face: exact (cap volume π h² (3r − h) / 3). Sphere crossing
// two or more faces: Gauss–Legendre quadrature (3 × 16 points per piece) over z of the exact
// disc ∩ rectangle area,
// split at the heights where the disc meets a face or a corner (relative error < 1e-9).
double sphere_volume_in_box(const Vec3& centre, double r, const Vec3& lo, const Vec3& hi);

// particle_density [kg m⁻³], paper §2.4: 2640.
PorosityResult porosity_in_box(std::span<const Vec3> position, std::span<const double> radius,
                               const Vec3& lo, const Vec3& hi, double particle_density = 2640.0);

// =======================================================================================
// 3. Crack statistics and particle speeds
// =======================================================================================
// Broken-bond records as the DEM writes them (dem.hpp CrackRecord: mode, material,
// area_m2, ...). The tally reads only mode (0 tensile, 1 shear), material (0 matrix,
// 1 coating) and the crack area [m²], named `area_m2` or `area`; no record type is defined
// here, so the DEM's own vector is passed as it is.
template <class R>
concept CrackLike = requires(const R& r) {
  { static_cast<int>(r.mode) } -> std::convertible_to<int>;
  { static_cast<int>(r.material) } -> std::convertible_to<int>;
} && (requires(const R& r) { { static_cast<double>(r.area_m2) } -> std::convertible_to<double>; } ||
      requires(const R& r) { { static_cast<double>(r.area) } -> std::convertible_to<double>; });

template <CrackLike R>
double crack_area(const R& r) {
  if constexpr (requires { r.area_m2; }) return static_cast<double>(r.area_m2);
  else return static_cast<double>(r.area);
}

// Counts by [mode][material] (mode 0 tensile, 1 shear; material 0 matrix, 1 coating).
struct CrackCounts {
  std::array<std::array<std::int64_t, 2>, 2> count{};  // [-]
  double area = 0.0;                                   // [m²] crack surface
  std::int64_t total() const {
    return count[0][0] + count[0][1] + count[1][0] + count[1][1];
  }
  std::int64_t by_mode(int mode) const { return count[mode][0] + count[mode][1]; }
  std::int64_t by_material(int mat) const { return count[0][mat] + count[1][mat]; }
};

// Cracks of one pressure step and cumulative since the start. `update` treats the records
// past those already seen as new (the DEM appends records; it never removes them).
struct CrackTally {
  CrackCounts step;        // cracks new in the last update
  CrackCounts cumulative;  // all cracks so far
  std::size_t n_seen = 0;  // records consumed

  template <CrackLike R>
  void update(std::span<const R> records) {
    step = CrackCounts{};
    for (std::size_t k = n_seen; k < records.size(); ++k) {
      const R& r = records[k];
      const int m = static_cast<int>(r.mode), mat = static_cast<int>(r.material);
      // mode and material are 0 or 1 (an out-of-range label is a caller bug)
      assert((m == 0 || m == 1) && (mat == 0 || mat == 1));
      const int mi = m == 0 ? 0 : 1, ti = mat == 0 ? 0 : 1;
      ++step.count[mi][ti];
      step.area += crack_area(r);
    }
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) cumulative.count[a][b] += step.count[a][b];
    cumulative.area += step.area;
    n_seen = records.size();
  }
  template <CrackLike R>
  void update(const std::vector<R>& records) { update(std::span<const R>(records)); }
};

// Speed statistics over particles and over the DEM steps of a pressure step (Welford):
// mean and standard deviation of |v| over every (particle, sample) pair.
struct SpeedStats {
  std::int64_t n = 0;
  double mean = 0.0;  // [m s⁻¹]
  double m2 = 0.0;    // [m² s⁻²] Σ (|v| − mean)²
  double max = 0.0;   // [m s⁻¹]
  void clear() { *this = SpeedStats{}; }
  void add(std::span<const Vec3> velocity);
  double stddev() const { return n > 1 ? std::sqrt(m2 / static_cast<double>(n)) : 0.0; }
};

// =======================================================================================
// Pore graph: the minimal description of a pore network the flow observables need
// =======================================================================================
// Views into the caller's arrays (no copy): the fields of PoreNetwork (pore_network.hpp)
// with the same names map onto it directly (flow_graph_of). Throat t joins pores
// throat_pores[t][0] and throat_pores[t][1].
struct FlowGraph {
  std::span<const Vec3> pore_centre;           // [m] (n_pores)
  std::span<const double> pore_volume;         // [m³] (n_pores) (optional: may be empty)
  std::span<const std::uint8_t> pore_faces;    // box faces a pore touches (face_bit(BoxFace) mask)
  std::span<const std::array<std::int32_t, 2>> throat_pores;  // (n_throats)
  std::span<const double> throat_radius;       // [m] inscribed radius (n_throats)
  std::span<const double> throat_area;         // [m²] void area (optional: may be empty)
  std::size_t n_pores() const { return pore_centre.size(); }
  std::size_t n_throats() const { return throat_radius.size(); }
};
// Checks sizes and indices; throws drilos::Error naming the first bad entry.
void validate(const FlowGraph& graph);
// View of a PoreNetwork (no copy). DrainageState::phase (kWater = 1, kAir = 0) is directly the
// `open` mask of the water-filled network below.
inline FlowGraph flow_graph_of(const PoreNetwork& net) {
  return FlowGraph{.pore_centre = net.pore_centre, .pore_volume = net.pore_volume,
                   .pore_faces = net.pore_faces, .throat_pores = net.throat_pores,
                   .throat_radius = net.throat_radius, .throat_area = net.throat_area};
}

// =======================================================================================
// 4. Directional permeability of the water-filled network (pore-network Stokes flow)
// =======================================================================================
enum class Conductance {
  kInscribedPoiseuille,  // g = π r⁴ / (8 μ L), r the throat inscribed radius
  kVoidAreaPoiseuille,   // g = A_void r² / (8 μ L) (YADE form with r_h → inscribed r)
};
// kCholesky: Eigen SimplicialLDLT (AMD ordering), exact to round-off, cost ~ n² on 3D
// networks. kConjugateGradient: CG preconditioned by aggregation AMG (one V-cycle, symmetric
// Gauss–Seidel), ~n^1.25; Jacobi or incomplete-Cholesky CG stall on the 10⁸ conductance
// contrast of real networks (measured 20× slower than LDLT at 6000 pores).
enum class FlowSolver { kAuto, kCholesky, kConjugateGradient };

struct PermeabilitySettings {
  double viscosity = 1.0e-3;  // [Pa s] water, 20 °C
  double pressure_drop = 1.0; // [Pa] imposed between the two faces (k does not depend on it)
  Conductance conductance = Conductance::kInscribedPoiseuille;
  FlowSolver solver = FlowSolver::kAuto;  // kAuto: Cholesky up to 10 000 unknowns, else AMG-CG
  double cg_tolerance = 1e-12;            // relative residual for conjugate gradients
  double max_imbalance = 1e-6;            // |Q_in − Q_out| / Q_in above this is an error
  double min_length = 1e-12;              // [m] floor on the pore-centre distance L
};

struct AxisFlow {
  double permeability = 0.0;  // [m²] k = Q μ L_box / (A ΔP); 0 when not percolating
  double inflow = 0.0;        // [m³ s⁻¹] Q into the low face pores
  double outflow = 0.0;       // [m³ s⁻¹] Q out of the high face pores
  int n_unknowns = 0;         // interior pores solved for
  bool percolating = false;   // a water path joins the two faces
  double residual = 0.0;      // relative residual ‖A p − b‖ / ‖b‖ of the solve
  int iterations = 0;         // conjugate-gradient iterations (0 for the direct solve)
  double imbalance = 0.0;     // |Q_in − Q_out| / Q_in: mass conservation of the solution
};

struct PermeabilityWorkspace;  // buffers reused between calls (defined in the source)
struct PermeabilityWorkspaceHandle {
  PermeabilityWorkspaceHandle();
  ~PermeabilityWorkspaceHandle();
  PermeabilityWorkspaceHandle(const PermeabilityWorkspaceHandle&) = delete;
  PermeabilityWorkspaceHandle& operator=(const PermeabilityWorkspaceHandle&) = delete;
  PermeabilityWorkspace* ws;
};

// Flow along `axis` through pores with open[i] != 0 (water-filled) and open throats
// (radius > 0) whose two pores are open: pressure ΔP on the open pores touching the low face, 0 on those touching
// the high face (a pore touching both is held at ΔP), mass balance Σ_j g_ij (p_i − p_j) = 0
// in every other open pore connected to a face; open pores joined to no face carry no flow.
// Q is the flux leaving the low-face pores. Throws drilos::Error if the solve fails.
AxisFlow directional_permeability(const FlowGraph& graph, std::span<const std::uint8_t> open,
                                  int axis, const Vec3& box_lo, const Vec3& box_hi,
                                  const PermeabilitySettings& settings,
                                  PermeabilityWorkspaceHandle& workspace);

// =======================================================================================
// 5. Geometric tortuosity (shortest path through connected pores, top to bottom)
// =======================================================================================
struct TortuosityResult {
  double tortuosity = 0.0;       // [-] shortest path / box height (NaN if no path)
  double mean_tortuosity = 0.0;  // [-] mean over reached bottom pores of their path / height
  double path_length = 0.0;      // [m] shortest path, top face → bottom face
  int n_path_pores = 0;          // pores on the shortest path
  bool connected = false;
};

struct TortuosityWorkspace {
  std::vector<double> dist;
  std::vector<std::int32_t> prev;
  std::vector<std::int32_t> adj_start, adj;  // CSR adjacency (pore → (neighbour, throat))
  std::vector<std::pair<double, std::int32_t>> heap;
};

// Multi-source Dijkstra over pores with open[i] != 0 (empty span: all pores), edges = open
// throats (radius > 0) between two open pores weighted by the distance between pore centres. The path starts on
// the high face of `axis` (entry cost: face coordinate − centre coordinate of a pore touching
// it) and ends on the low face (exit cost likewise), so a straight chain gives exactly 1.
// τ = path length / (hi − lo)[axis].
TortuosityResult geometric_tortuosity(const FlowGraph& graph, std::span<const std::uint8_t> open,
                                      int axis, const Vec3& box_lo, const Vec3& box_hi,
                                      TortuosityWorkspace& workspace);

// =======================================================================================
// 6. Inter-aggregate pore area on a fixed horizontal section (paper §2.7, Fig. 10b)
// =======================================================================================
// The plane z = z_section is rasterised in square pixels (centres sampled). A pixel is
// solid if its centre lies inside the section disc of a sphere, radius √(r² − (z − zc)²).
// Intra-aggregate = a pore pixel inside the convex hull, in the plane, of the section discs
// of one aggregate (the aggregate's outline: pores between its primaries); particles with
// aggregate id < 0 (coating, loose primaries) form one pseudo-aggregate per material.
// Inter-aggregate = every other pore pixel (gaps between aggregates, and cracks that open
// outside an aggregate's outline). Hulls are polygons through `hull_samples` points on each
// disc (inscribed: error ≤ r (1 − cos(π / hull_samples)) inward).
struct SectionSettings {
  double z = std::numeric_limits<double>::quiet_NaN();  // [m] plane height; NaN = box middle
  double pixel = 3.0e-6;                                // [m] pixel size (paper: 3 µm)
  int hull_samples = 32;                                // points per disc on the hull
};

struct SectionResult {
  double pore_area = 0.0;   // [m²] all pore pixels
  double inter_area = 0.0;  // [m²] inter-aggregate pore pixels
  double intra_area = 0.0;  // [m²] pore pixels inside an aggregate outline
  double solid_area = 0.0;  // [m²]
  int nx = 0, ny = 0;       // pixels
};

struct SectionWorkspace {
  std::vector<std::uint8_t> mask;  // 0 pore, 1 solid, 2 intra pore (nx × ny)
  std::vector<Eigen::Vector2d> points;
  std::vector<Eigen::Vector2d> hull;
  std::vector<std::int32_t> order;   // particles sorted by group
  std::vector<std::int64_t> group_key;
};

// aggregate: id per particle (may be empty: then every pore pixel is inter-aggregate);
// material: per particle (may be empty), used only for the aggregate id < 0 groups.
SectionResult section_pore_area(std::span<const Vec3> position, std::span<const double> radius,
                                std::span<const std::int32_t> aggregate,
                                std::span<const std::int32_t> material, const Vec3& box_lo,
                                const Vec3& box_hi, const SectionSettings& settings,
                                SectionWorkspace& workspace);

// The section raster of a box (lo, hi) at `pixel` [m] must fit in memory: more than
// kMaxSectionPixels pixels (a 256 MiB mask: a box far larger than the paper's sample, or
// coordinates not in metres) throws a drilos::Error naming `where`, the pixel count and the
// smallest pixel that fits. section_pore_area checks it too; a run checks it on its packing
// before the first step. Returns a warning ("" if none) when the pixel exceeds half the
// smallest radius `r_min` (section discs resolved by fewer than 2 pixels per radius).
inline constexpr double kMaxSectionPixels = 268435456.0;  // 2^28
std::string check_section_resolution(const Vec3& box_lo, const Vec3& box_hi, double r_min, double pixel,
                                     const std::string& where);

// =======================================================================================
// 7. Throat radius distribution (paper §3.1, Fig. 6)
// =======================================================================================
// Classes: P1 r > 1e-4 m; P2 1e-5 < r ≤ 1e-4; P3 1.3e-6 < r ≤ 1e-5; P4 r ≤ 1.3e-6.
inline constexpr std::array<double, 3> kThroatClassBounds = {1.0e-4, 1.0e-5, 1.3e-6};  // [m]

struct ThroatHistogramSettings {
  double r_min = 1.0e-7;   // [m] low edge of the first log bin
  double r_max = 1.0e-3;   // [m] high edge of the last log bin
  int n_bins = 40;         // log-spaced bins (10 per decade by default)
};

// Closed throats (radius ≤ 0: the spheres overlap across the facet) are counted apart and
// left out of the classes and the histogram, as in pore_network.hpp's throat_radius_classes.
struct ThroatDistribution {
  std::array<std::int64_t, 4> class_count{};  // P1..P4 (open throats)
  std::array<double, 4> class_fraction{};     // [-] count / n_open
  std::vector<double> bin_edges;              // [m] (n_bins + 1)
  std::vector<std::int64_t> bin_count;        // (n_bins)
  std::int64_t underflow = 0, overflow = 0;   // open throats below r_min / at or above r_max
  std::int64_t n_open = 0, n_closed = 0;
};

// Class index 0..3 (P1..P4) of a throat radius [m].
int throat_class(double r);
ThroatDistribution throat_distribution(std::span<const double> throat_radius,
                                       const ThroatHistogramSettings& settings = {});

// =======================================================================================
// ParaView output (VTK XML PolyData, ASCII), written atomically
// =======================================================================================
// Any number of named per-point arrays with 1 or 3 components, stored as Float64 (`data`)
// or Int32 (`int_data`, used when `data` is empty).
struct VtkArray {
  std::string name;
  int components = 1;                        // 1 or 3
  std::span<const double> data;              // (components × n_points)
  std::span<const std::int32_t> int_data;    // (components × n_points)
};
// Flat view of 3-vectors as 3 n doubles (Eigen::Vector3d is 3 packed doubles).
inline std::span<const double> as_doubles(std::span<const Vec3> v) {
  return v.empty() ? std::span<const double>{} : std::span<const double>(v.data()->data(), 3 * v.size());
}
// Writes points with their arrays as a .vtp file (one vertex cell per point), through
// drilos::AtomicFile. Throws drilos::Error naming the array whose size does not match.
void write_vtp_points(const std::string& path, std::span<const Vec3> points,
                      std::span<const VtkArray> arrays);

// Particles for ParaView (the paper's videos): point data radius [m], displacement [m],
// velocity [m s⁻¹], force [N], broken_bonds [-]. Empty spans are left out.
struct ParticleFrame {
  std::span<const Vec3> position;        // [m]
  std::span<const double> radius;        // [m]
  std::span<const Vec3> displacement;    // [m] from the initial packing
  std::span<const Vec3> velocity;        // [m s⁻¹]
  std::span<const Vec3> force;           // [N]
  std::span<const std::int32_t> broken_bonds;  // [-] broken bonds per particle
};
void write_particles_vtp(const std::string& path, const ParticleFrame& frame);
// Pores as points at their centres: volume [m³], phase (0 water, 1 air, as given).
void write_pores_vtp(const std::string& path, std::span<const Vec3> centre,
                     std::span<const double> volume, std::span<const std::uint8_t> phase);

}  // namespace drilos::core
