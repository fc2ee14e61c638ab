#pragma once
// The pore network of a sphere packing in an axis-aligned box (seed paper §2.2,
// docs/physics.md §3): the regular (weighted Delaunay) triangulation of the sphere centres
// with weights r², each finite tetrahedron a pore body, each facet between two pores a pore
// throat. A constant model in the MuJoCo sense: built once from positions, read by drainage
// and the coupling.
//
// Boundaries. The box is closed, as in YADE, by six fictitious spheres of radius
// `fictitious_radius_factor` × the largest box side, tangent to the six faces at their
// centres: they only fix the *combinatorics* (which cells touch which wall). All geometry
// of boundary pores and throats (volume, body radius, area, normal, force factors) is then
// computed exactly in the limit of an infinite fictitious radius, i.e. with the wall plane
// itself: a cell (a, b, c, wall) is the prism between triangle abc and its orthogonal
// projection on the wall, a cell (a, b, wall1, wall2) the edge ab swept to both walls, a cell
// (a, wall1, wall2, wall3) the box between a and the corner. These regions tile the box, so
// boundary pores hold exactly "the part of the cell inside the box" and the pore volumes sum
// to the box void volume. (YADE computes the same prisms but with ad hoc sphere volumes.)
//
// CGAL types live only in core/src/pore/*.cpp; the kept triangulation (for point location
// after re-triangulation) sits behind a shared, immutable handle.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "drilos/core/packing_data.hpp"

namespace drilos::core {

// Box faces, in YADE's order. A pore or throat vertex id >= 0 is a particle index; a
// negative id is a box face: id = -1 - face (kFaceXmin -> -1, ..., kFaceZmax -> -6).
enum BoxFace : std::int32_t { kFaceXmin = 0, kFaceXmax, kFaceYmin, kFaceYmax, kFaceZmin, kFaceZmax };
constexpr std::int32_t face_vertex_id(std::int32_t face) { return -1 - face; }
constexpr bool is_face_vertex(std::int32_t id) { return id < 0; }
constexpr std::int32_t face_of_vertex(std::int32_t id) { return -1 - id; }
// Outward unit normal of box face f (2 × axis, + 1 for the upper face).
inline Vec3 face_outward_normal(int f) {
  Vec3 out = Vec3::Zero();
  out[f / 2] = (f % 2 == 0) ? -1.0 : 1.0;
  return out;
}
// The face of an axis (0 x, 1 y, 2 z) and side (0 low, 1 high): face = 2 axis + side.
constexpr BoxFace box_face(int axis, int side) { return static_cast<BoxFace>(2 * axis + side); }
constexpr std::uint8_t face_bit(std::int32_t face) { return static_cast<std::uint8_t>(1u << face); }

// Entry radius of a wall throat (a throat with a box-face vertex).
enum class WallThroatRadius : std::uint8_t {
  // MS-P with the wall as a flat, perfectly wetted solid (contact angle 0), like the
  // throats between three spheres. Matches the exact MS-P meniscus of a sphere pair on a
  // plane to 1e-6 (tests WallThroatEntryRadius.*).
  ms_p,
  // The throat's inscribed circle (throat_radius), as YADE's
  // TwoPhaseFlowEngine::computeEffPoreThroatRadius does for facets with a fictitious
  // vertex: larger than the MS-P radius (R/4 against 0.1435 R for two touching equal spheres
  // on a plane), so air enters along the walls at lower pc. For comparisons with YADE.
  inscribed,
};

struct PoreNetworkSettings {
  // Entry radius of the throats with a box-face vertex (throat_entry_radius).
  WallThroatRadius wall_throat_radius = WallThroatRadius::ms_p;
  // Radius of each box-closing fictitious sphere / largest box side [-] (YADE: 5e4). Used
  // for the triangulation's combinatorics only; geometry uses the exact wall planes.
  double fictitious_radius_factor = 5.0e4;
  // In-facet wall line approximated, for the MS-P entry radius only, by a circle of radius
  // wall_circle_factor × the facet's size [-] (sagitta 1e-5 of the facet for 1e4).
  double wall_circle_factor = 1.0e4;
  // MS-P bisection: stop when the bracket is below msp_rel_tolerance × the inscribed radius.
  double msp_rel_tolerance = 1.0e-10;
  int msp_max_iterations = 200;
  // Precompute the fluid force factors (pressure_forces, meniscus_forces).
  bool compute_force_factors = true;
  // Inscribed and MS-P entry radii of the throats (throat_radius, throat_entry_radius), about
  // 40 % of a build. Only invasion and the throat observables need them: a network rebuilt
  // for the fluid forces alone (e.g. during a mechanical equilibration) may skip them; its
  // radii are then NaN, has_throat_radii is false and invade() refuses it.
  bool compute_throat_radii = true;
  // Pore volumes and inscribed body radii (pore_volume, pore_radius): only invasion,
  // saturation and the observables read them, so a forces-only rebuild may skip them too
  // (the solid angles, the inscribed spheres and the wall caps). Without them both are NaN,
  // has_pore_sizes is false and invade() and saturation() refuse the network; everything
  // else is bit-identical to a full build.
  bool compute_pore_sizes = true;
  // OpenMP over pores/throats for the geometry (results do not depend on the thread count).
  bool parallel_geometry = true;
  // move_pore_network: a cell of four particles may turn over by at most this much, as a
  // signed volume 6V ≥ −move_flip_tolerance × (its longest edge)³ [-] (a regular tetrahedron
  // has 6V = 0.71 L³). The regular triangulation of a packing is full of slivers (four nearly
  // co-spherical centres, 6V of 1e-3 L³ and less) that turn over under the smallest moves;
  // such a cell overlaps its neighbours by at most that volume, and the pressure on each
  // sphere sector still cancels between the two cells of every facet. 0 (the default): every
  // cell must stay positively oriented. With 1e-2 the demo's soft probes (E 1e5 Pa) lost a
  // grain through the floor, so the coupled run keeps the default. Cells with a box-face
  // vertex must always stay oriented.
  double move_flip_tolerance = 0.0;
};

namespace detail {
struct Triangulation;  // CGAL Regular_triangulation_3 + cell -> pore map (core/src/pore)
}

struct PoreNetwork {
  std::int32_t n_particles = 0;  // particles given to build_pore_network
  Vec3 box_lo = Vec3::Zero();    // [m]
  Vec3 box_hi = Vec3::Zero();    // [m]

  // Pores (n_pores each): finite cells of the regular triangulation with at most three
  // box-face vertices and no two opposite faces.
  std::vector<std::array<std::int32_t, 4>> pore_vertex;  // particle index or face_vertex_id()
  std::vector<double> pore_volume;   // [m³] void volume inside the box (region − solid parts)
  std::vector<double> pore_radius;   // [m] inscribed sphere tangent to the 4 spheres/walls (0 if none)
  std::vector<Vec3> pore_centre;     // [m] a point inside the pore region (its vertex centroid)
  std::vector<std::uint8_t> pore_faces;  // bitmask of box faces the pore touches (face_bit)
  bool has_pore_sizes = true;        // false: built with compute_pore_sizes = false (NaN volumes, radii)

  // Throats (n_throats each): facets shared by two pores.
  std::vector<std::array<std::int32_t, 2>> throat_pores;   // the two pores
  std::vector<std::array<std::int32_t, 3>> throat_vertex;  // particle index or face_vertex_id()
  std::vector<double> throat_radius;        // [m] inscribed (Apollonius) circle; 0 if closed
  std::vector<double> throat_entry_radius;  // [m] MS-P meniscus radius, θ = 0; 0 if closed (wall
                                            // throats: see PoreNetworkSettings::wall_throat_radius)
  bool has_throat_radii = true;             // false: built with compute_throat_radii = false (NaN radii)
  std::vector<double> throat_area;          // [m²] void area of the facet (≥ 0)
  std::vector<Vec3> throat_normal;          // unit normal, from throat_pores[0] to [1]
  std::vector<double> throat_length;        // [m] distance between the two pore centres
  std::vector<std::array<double, 3>> throat_sector_area;  // [m²] sphere sector of each vertex in the facet (0: face)

  // CSR adjacency pore -> throats: throats of pore p are
  // pore_throat[pore_throat_offset[p] .. pore_throat_offset[p+1]).
  std::vector<std::int32_t> pore_throat_offset;  // n_pores + 1
  std::vector<std::int32_t> pore_throat;
  // Throat across facet j of pore p (the facet opposite pore_vertex[p][j]), -1 towards a cell
  // that is not a pore.
  std::vector<std::array<std::int32_t, 4>> pore_facet_throat;

  // Fluid force factors (compute_force_factors), see pressure_forces / meniscus_forces.
  // Force on the particle pore_vertex[p][v] from a uniform pressure P in pore p is
  // P × pore_force_factor[p][v]  [m²]  (zero for face vertices). Σ over the facets of pore p
  // through vertex v of (sphere sector area in the facet) × (outward facet normal).
  std::vector<std::array<Vec3, 4>> pore_force_factor;
  // Force on wall f from pore p at pressure P: P × pore_wall_area[p][slot] × (outward
  // normal of face f), slot = the vertex slot of the face in pore_vertex[p] [m²].
  std::vector<std::array<double, 4>> pore_wall_area;
  // Meniscus share of throat t for its vertex k: contact-line length share ℓk / Σℓ times the
  // throat void area [m²] (YADE: A_f θk rk / Σ θ r). Zero for face vertices.
  std::vector<std::array<double, 3>> throat_meniscus_area;

  // Wall time of the build stages [s] (profiling; not part of the physics)
  struct BuildTimings {
    double triangulation = 0.0;    // CGAL insertion of the weighted points
    double pore_geometry = 0.0;    // classification, volumes, body radii, force factors
    double throat_geometry = 0.0;  // areas, normals, inscribed and MS-P entry radii
  } timings;

  // Particles not in the triangulation (hidden by the regular triangulation's weights).
  std::vector<std::int32_t> hidden_particles;

  // The kept triangulation (point location); shared and immutable, so copies are cheap.
  std::shared_ptr<const detail::Triangulation> triangulation;
  // The geometry was moved off the triangulation's points (move_pore_network): the cells are
  // those of the positions the network was built at, the geometry that of later positions.
  bool moved = false;
  std::int32_t n_turned_cells = 0;  // of a moved network: its cells turned over within move_flip_tolerance

  std::int32_t n_pores() const { return static_cast<std::int32_t>(pore_volume.size()); }
  std::int32_t n_throats() const { return static_cast<std::int32_t>(throat_radius.size()); }
  std::span<const std::int32_t> throats_of(std::int32_t p) const {
    return {pore_throat.data() + pore_throat_offset[p],
            static_cast<std::size_t>(pore_throat_offset[p + 1] - pore_throat_offset[p])};
  }
  std::int32_t other_pore(std::int32_t t, std::int32_t p) const {
    return throat_pores[t][0] == p ? throat_pores[t][1] : throat_pores[t][0];
  }
};

// Builds the network. Throws drilos::Error on an empty packing, mismatched sizes, a
// non-positive or non-finite radius, an empty box, or a centre outside the box.
PoreNetwork build_pore_network(const std::vector<Vec3>& positions, const std::vector<double>& radii,
                               const Vec3& box_lo, const Vec3& box_hi,
                               const PoreNetworkSettings& settings = {});

// Moves a network to new positions keeping its cells: the same pores and throats, numbered
// and connected as before, with the geometry the fluid forces read (pore centres and wall
// areas, throat areas, normals, lengths, sectors and meniscus shares, force factors)
// recomputed from `positions` for every pore with a vertex flagged in `moved` (or on a box
// face that moved) and for each of those pores' throats; the rest is kept as it was, so the
// result is bit for bit that of flagging every particle whose position changed. The cells,
// made for the positions of the build, are in general no longer the regular triangulation of
// the new positions, but they still tile the box while each keeps its orientation: returns
// false, with the network untouched, when a pore cell is no longer positively oriented
// (exact predicate; a sliver of four particles may turn over by move_flip_tolerance) or a
// centre is outside the box; the caller then builds afresh. Like a
// forces-only build, the moved network has no pore sizes or throat radii (NaN; invade()
// refuses it); a phase transfer from it gives each new pore with the same four vertices as
// one of its pores that pore's phase, and locates the others in its triangulation, whose
// points are those of the build. Throws drilos::Error on sizes that are not the network's
// or a network without force factors.
// `changes` (optional): the pores and throats whose geometry the move recomputed, ascending
// (empty when it returns false), for callers that keep quantities derived from the geometry
// and update only those (FluidForceField, drainage.hpp).
struct PoreMoveChanges {
  std::vector<std::int32_t> pores, throats;
};
bool move_pore_network(PoreNetwork& network, const std::vector<Vec3>& positions, const std::vector<double>& radii,
                       const Vec3& box_lo, const Vec3& box_hi, const std::vector<std::uint8_t>& moved,
                       const PoreNetworkSettings& settings = {}, PoreMoveChanges* changes = nullptr);

// The pore whose triangulation cell contains `point`, -1 if none (outside the box closure).
std::int32_t locate_pore(const PoreNetwork& network, const Vec3& point);

// Fluid pressure forces (docs/physics.md §5): force_out[i] (resized to n_particles, overwritten)
// = Σ over pores p incident to particle i of pore_pressure[p] × pore_force_factor[p][v], the
// integral of the pore's pressure over the part of the sphere surface inside that pore.
// Optional wall_force_out (6, overwritten): force on each box face [N].
void pressure_forces(const PoreNetwork& network, const std::vector<double>& pore_pressure,
                     std::vector<Vec3>& force_out, std::array<Vec3, 6>* wall_force_out = nullptr);

// Meniscus forces (seed Eq. 3–4, θ = 0): on each throat t with capillary_pressure[t] ≠ 0 (the
// pressure difference between pore throat_pores[t][0] and [1], pc = p0 − p1 > 0 when pore 0
// holds air and pore 1 water), each of its spheres k gets
// capillary_pressure[t] × throat_meniscus_area[t][k] × throat_normal[t]: the meniscus,
// held by surface tension along the contact lines, pulls the grains towards the water.
// Adds to force_out (must have n_particles entries).
void meniscus_forces(const PoreNetwork& network, const std::vector<double>& capillary_pressure,
                     std::vector<Vec3>& force_out);

// Throat size classes of the seed paper (Fig. 6): P1 > 1e-4 m, 1e-5 < P2 ≤ 1e-4,
// 1.3e-6 < P3 ≤ 1e-5, P4 ≤ 1.3e-6 m (open throats only, radius > 0).
struct ThroatRadiusClasses {
  static constexpr std::array<double, 3> kBounds = {1.0e-4, 1.0e-5, 1.3e-6};  // [m]
  std::array<std::int64_t, 4> count{};   // P1..P4
  std::array<double, 4> fraction{};      // count / total
  std::int64_t total = 0;
};
// Classifies `radii` (e.g. network.throat_radius or throat_entry_radius) [m]; radii ≤ 0 are
// closed throats and left out. If `interior_only`, throats with a face vertex are left out.
ThroatRadiusClasses throat_radius_classes(const PoreNetwork& network, const std::vector<double>& radii,
                                          bool interior_only = true);

// Geometry primitives (exposed for tests; all in metres).
namespace pore_geometry {
// Inscribed circle radius of three coplanar circles (centres c, radii r): circle externally
// tangent to all three, inside the triangle; 0 if the circles close the triangle.
double inscribed_circle_radius(const std::array<Vec3, 3>& c, const std::array<double, 3>& r);
// MS-P entry radius (contact angle 0) of a facet with three spheres (Princen; Joekar-Niasar
// 2010; Yuan & Chareyre 2017); 0 when the throat is closed.
double msp_entry_radius(const std::array<Vec3, 3>& c, const std::array<double, 3>& r,
                        double rel_tolerance = 1.0e-10, int max_iterations = 200);
// Inscribed sphere tangent to four spheres (centres c, radii r): smallest positive root of
// |x − c_i| = r_i + ρ, i = 0..3; 0 if none. Also returns the centre if `centre` != nullptr.
double inscribed_sphere_radius(const std::array<Vec3, 4>& c, const std::array<double, 4>& r,
                               Vec3* centre = nullptr);
// Solid angle of the cone spanned by a, b, c at the origin (Van Oosterom & Strackee 1983) [sr].
double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c);
}  // namespace pore_geometry

}  // namespace drilos::core
