// build_pore_network: CGAL regular triangulation of the packing closed by six fictitious
// spheres (YADE), then the geometry of every pore and throat in the limit of an infinite
// fictitious radius (exact wall planes; see pore_network.hpp for the boundary regions).
//
// Stages: validate → triangulate → classify cells into pores → pore geometry (volume, body
// radius, centre, force factors) → wall-cap corrections → throats (area, normal, inscribed
// and MS-P entry radii; wall throats: MS-P or inscribed, wall_throat_radius) → CSR adjacency.
#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

// CGAL's TDS trips GCC's flow-based null-dereference check when inlined (false positive).
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <Eigen/Geometry>

#include "drilos/base/error.hpp"
#include "drilos/core/pore_network.hpp"
#include "pore/geometry.hpp"
#include "pore/locate.hpp"

namespace drilos::core {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb0 = CGAL::Regular_triangulation_vertex_base_3<K>;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::int32_t, K, Vb0>;
// Hidden points are not kept in the cells: the network reads only which particles are
// vertices, and an insertion-only triangulation never un-hides a point; the cells are smaller
// and the TDS makes the same cells in the same order (same pore numbering).
using Cb0 = CGAL::Regular_triangulation_cell_base_3<K, CGAL::Triangulation_cell_base_3<K>, CGAL::Discard_hidden_points>;
using Cb = CGAL::Triangulation_cell_base_with_info_3<std::int32_t, K, Cb0>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb, CGAL::Sequential_tag>;
using RT = CGAL::Regular_triangulation_3<K, Tds>;
using WPoint = RT::Weighted_point;
using BPoint = RT::Bare_point;
}  // namespace

namespace detail {
// The kept triangulation: cell info = pore index (-1: not a pore).
struct Triangulation {
  RT rt;
  std::vector<RT::Vertex_handle> particle_vertex;  // per particle, null if hidden
  std::vector<RT::Cell_handle> pore_cell;          // per pore, its cell
};
}  // namespace detail

namespace {

using pore_detail::angle_between;
using pore_detail::lens_area;
using pore_detail::Plane;
constexpr double kPi = std::numbers::pi;

// A box face as a plane with inward normal.
struct Wall {
  int axis = 0;
  double pos = 0.0;   // [m] coordinate of the face
  double sign = 1.0;  // inward normal = sign × e_axis
  double height(const Vec3& x) const { return sign * (x[axis] - pos); }
  Vec3 inward() const { Vec3 n = Vec3::Zero(); n[axis] = sign; return n; }
  Vec3 outward() const { return -inward(); }
  Vec3 project(const Vec3& x) const { Vec3 y = x; y[axis] = pos; return y; }
  Plane plane() const { return {inward(), sign * pos}; }
};

struct Context {
  const std::vector<Vec3>* pos;
  const std::vector<double>* rad;
  std::array<Wall, 6> wall;
  PoreNetworkSettings settings;
};

// Area of the disc of radius r beyond a line at distance h from its centre [m²].
double segment_area(double r, double h) {
  if (h >= r) return 0.0;
  h = std::max(h, -r);
  return r * r * std::acos(h / r) - h * std::sqrt(std::max(0.0, r * r - h * h));
}

// Volume of the sphere cap beyond a plane at distance h from the centre [m³].
double cap_volume(double r, double h) {
  if (h >= r) return 0.0;
  h = std::max(h, -r);
  const double t = r - h;
  return kPi * t * t * (3.0 * r - t) / 3.0;
}

// Facet geometry shared by the force factors and the throats.
struct FacetGeom {
  Vec3 normal = Vec3::UnitZ();    // unit, unoriented
  Vec3 point = Vec3::Zero();      // a point of the facet plane
  std::array<double, 3> sector{}; // sphere sector area in the facet [m²] (0 for walls)
  std::array<double, 3> line{};   // contact-line length (sphere arcs, wall segments) [m]
  double area = 0.0;              // void area [m²]
  bool closed = false;            // no real vertex
  // MS-P circle configuration (walls as large circles)
  std::array<Vec3, 3> circle_centre{};
  std::array<double, 3> circle_radius{};
};

// Any unit vector perpendicular to u.
Vec3 any_perpendicular(const Vec3& u) {
  Vec3 a = Vec3::UnitX();
  if (std::abs(u.x()) > std::abs(u.y()) && std::abs(u.x()) > std::abs(u.z())) a = Vec3::UnitY();
  Vec3 n = u.cross(a);
  const double l = n.norm();
  return l > 0.0 ? Vec3(n / l) : Vec3(Vec3::UnitZ());
}

FacetGeom facet_geometry(const std::array<std::int32_t, 3>& ids, const Context& ctx, bool with_circles) {
  FacetGeom g;
  const auto& P = *ctx.pos;
  const auto& R = *ctx.rad;
  std::array<int, 3> real{}, face{};
  int n_real = 0, n_face = 0;
  for (int k = 0; k < 3; ++k) {
    if (is_face_vertex(ids[k])) face[n_face++] = k; else real[n_real++] = k;
  }
  if (n_real == 0) { g.closed = true; return g; }
  if (n_real == 3) {
    // Triangle of three spheres
    const Vec3 &a = P[ids[0]], &b = P[ids[1]], &c = P[ids[2]];
    const Vec3 cr = (b - a).cross(c - a);
    const double l = cr.norm();
    g.normal = l > 0.0 ? Vec3(cr / l) : any_perpendicular(b - a);
    g.point = a;
    const std::array<Vec3, 3> v = {a, b, c};
    double area = 0.5 * l;
    for (int k = 0; k < 3; ++k) {
      const double th = angle_between(v[(k + 1) % 3] - v[k], v[(k + 2) % 3] - v[k]);
      const double r = R[ids[k]];
      g.sector[k] = 0.5 * r * r * th;
      g.line[k] = r * th;
      area -= g.sector[k];
      // Half of each pairwise lens lies in the triangle and was subtracted twice
      const int j = (k + 1) % 3;
      area += 0.5 * lens_area((v[j] - v[k]).norm(), r, R[ids[j]]);
    }
    g.area = std::max(0.0, area);
    if (with_circles) {
      g.circle_centre = v;
      g.circle_radius = {R[ids[0]], R[ids[1]], R[ids[2]]};
    }
    return g;
  }
  if (n_real == 2) {
    // Two spheres and a wall: the trapezoid between segment ab and its projection
    const int ka = real[0], kb = real[1], kw = face[0];
    const Wall& w = ctx.wall[face_of_vertex(ids[kw])];
    const Vec3 &a = P[ids[ka]], &b = P[ids[kb]];
    const double ra = R[ids[ka]], rb = R[ids[kb]];
    const Vec3 out = w.outward();
    const Vec3 ab = b - a;
    const Vec3 cr = ab.cross(out);
    const double l = cr.norm();
    g.normal = l > 0.0 ? Vec3(cr / l) : any_perpendicular(out);
    g.point = a;
    const double ha = w.height(a), hb = w.height(b);
    const double l_par = (ab - ab.dot(out) * out).norm();
    const double tha = angle_between(ab, out), thb = angle_between(-ab, out);
    g.sector[ka] = 0.5 * ra * ra * tha;
    g.sector[kb] = 0.5 * rb * rb * thb;
    g.line[ka] = ra * tha;
    g.line[kb] = rb * thb;
    g.line[kw] = l_par;
    const double area = 0.5 * l_par * (ha + hb) - g.sector[ka] - g.sector[kb] +
                        0.5 * segment_area(ra, ha) + 0.5 * segment_area(rb, hb) +
                        0.5 * lens_area(ab.norm(), ra, rb);
    g.area = std::max(0.0, area);
    if (with_circles) {
      const double s = ab.norm() + ra + rb + std::abs(ha) + std::abs(hb);
      const double rw = ctx.settings.wall_circle_factor * s;
      g.circle_centre[ka] = a;
      g.circle_radius[ka] = ra;
      g.circle_centre[kb] = b;
      g.circle_radius[kb] = rb;
      g.circle_centre[kw] = w.project(0.5 * (a + b)) + rw * out;
      g.circle_radius[kw] = rw;
    }
    return g;
  }
  // One sphere and two walls: the rectangle between a and the box edge
  const int ka = real[0], k1 = face[0], k2 = face[1];
  const Wall& w1 = ctx.wall[face_of_vertex(ids[k1])];
  const Wall& w2 = ctx.wall[face_of_vertex(ids[k2])];
  const Vec3& a = P[ids[ka]];
  const double ra = R[ids[ka]];
  g.normal = w1.outward().cross(w2.outward()).normalized();
  g.point = a;
  const double h1 = w1.height(a), h2 = w2.height(a);
  g.sector[ka] = 0.25 * kPi * ra * ra;
  g.line[ka] = 0.5 * kPi * ra;
  g.line[k1] = h2;
  g.line[k2] = h1;
  g.area = std::max(0.0, h1 * h2 - g.sector[ka] + 0.5 * segment_area(ra, h1) + 0.5 * segment_area(ra, h2));
  if (with_circles) {
    const double s = ra + std::abs(h1) + std::abs(h2);
    const double rw = ctx.settings.wall_circle_factor * s;
    g.circle_centre[ka] = a;
    g.circle_radius[ka] = ra;
    g.circle_centre[k1] = w1.project(a) + rw * w1.outward();
    g.circle_radius[k1] = rw;
    g.circle_centre[k2] = w2.project(a) + rw * w2.outward();
    g.circle_radius[k2] = rw;
  }
  return g;
}

// Geometry of one pore (a cell with 0..3 wall vertices on distinct axes).
struct PoreGeom {
  double region = 0.0;             // [m³] region volume inside the box
  double solid = 0.0;              // [m³] Σ r³ Ω / 3 over real vertices
  std::array<double, 4> omega{};   // solid angle at each slot [sr] (0 for walls)
  double radius = 0.0;
  Vec3 centre = Vec3::Zero();
  std::uint8_t faces = 0;
  std::array<double, 4> wall_area{};
};

// sizes = false: region, centre, faces and wall areas only (no solid angles or body radius;
// the fields computed are bit-identical to a full call's).
PoreGeom pore_geometry_of(const std::array<std::int32_t, 4>& ids, const Context& ctx, bool sizes) {
  PoreGeom g;
  const auto& P = *ctx.pos;
  const auto& R = *ctx.rad;
  std::array<int, 4> real{}, face{};
  int n_real = 0, n_face = 0;
  for (int k = 0; k < 4; ++k) {
    if (is_face_vertex(ids[k])) {
      face[n_face++] = k;
      g.faces |= face_bit(face_of_vertex(ids[k]));
    } else {
      real[n_real++] = k;
    }
  }
  auto wall_of = [&](int slot) -> const Wall& { return ctx.wall[face_of_vertex(ids[slot])]; };
  // Spheres and planes of the inscribed-sphere problem
  std::array<Vec3, 4> sc{};
  std::array<double, 4> sr{};
  std::array<Plane, 4> pl{};
  for (int i = 0; i < n_real; ++i) { sc[i] = P[ids[real[i]]]; sr[i] = R[ids[real[i]]]; }
  for (int j = 0; j < n_face; ++j) pl[j] = wall_of(face[j]).plane();
  if (sizes) g.radius = pore_detail::inscribed_sphere(sc.data(), sr.data(), n_real, pl.data(), nullptr);

  if (n_face == 0) {
    // Tetrahedron
    const Vec3 &a = sc[0], &b = sc[1], &c = sc[2], &d = sc[3];
    g.region = std::abs((b - a).dot((c - a).cross(d - a))) / 6.0;
    g.centre = 0.25 * (a + b + c + d);
    if (!sizes) return g;
    for (int i = 0; i < 4; ++i) {
      const Vec3& o = sc[i];
      g.omega[real[i]] = pore_geometry::solid_angle(sc[(i + 1) % 4] - o, sc[(i + 2) % 4] - o, sc[(i + 3) % 4] - o);
    }
  } else if (n_face == 1) {
    // Prism between triangle abc and its projection on the wall
    const Wall& w = wall_of(face[0]);
    const Vec3 &a = sc[0], &b = sc[1], &c = sc[2];
    const double a_proj = 0.5 * std::abs((b - a).cross(c - a)[w.axis]);
    g.region = a_proj * (w.height(a) + w.height(b) + w.height(c)) / 3.0;
    g.centre = (a + b + c + w.project(a) + w.project(b) + w.project(c)) / 6.0;
    g.wall_area[face[0]] = a_proj;
    if (!sizes) return g;
    const Vec3 out = w.outward();
    for (int i = 0; i < 3; ++i) {
      const Vec3& o = sc[i];
      g.omega[real[i]] = pore_geometry::solid_angle(sc[(i + 1) % 3] - o, sc[(i + 2) % 3] - o, out);
    }
  } else if (n_face == 2) {
    // Edge ab swept to both walls
    const Wall& w1 = wall_of(face[0]);
    const Wall& w2 = wall_of(face[1]);
    const int axis3 = 3 - w1.axis - w2.axis;
    const Vec3 &a = sc[0], &b = sc[1];
    const double len = std::abs((b - a)[axis3]);
    const double h1a = w1.height(a), h1b = w1.height(b), h2a = w2.height(a), h2b = w2.height(b);
    g.region = len * (h1a * h2a / 3.0 + h1b * h2b / 3.0 + (h1a * h2b + h1b * h2a) / 6.0);
    g.centre = (a + b + w1.project(a) + w1.project(b) + w2.project(a) + w2.project(b) +
                w2.project(w1.project(a)) + w2.project(w1.project(b))) / 8.0;
    g.wall_area[face[0]] = len * 0.5 * (h2a + h2b);
    g.wall_area[face[1]] = len * 0.5 * (h1a + h1b);
    if (!sizes) return g;
    g.omega[real[0]] = pore_geometry::solid_angle(b - a, w1.outward(), w2.outward());
    g.omega[real[1]] = pore_geometry::solid_angle(a - b, w1.outward(), w2.outward());
  } else {
    // Box between a and the corner
    const Wall& w1 = wall_of(face[0]);
    const Wall& w2 = wall_of(face[1]);
    const Wall& w3 = wall_of(face[2]);
    const Vec3& a = sc[0];
    const double h1 = w1.height(a), h2 = w2.height(a), h3 = w3.height(a);
    g.region = h1 * h2 * h3;
    g.centre = 0.5 * (a + w3.project(w2.project(w1.project(a))));
    g.wall_area[face[0]] = h2 * h3;
    g.wall_area[face[1]] = h1 * h3;
    g.wall_area[face[2]] = h1 * h2;
    if (!sizes) return g;
    g.omega[real[0]] = 0.5 * kPi;
  }
  for (int i = 0; i < n_real; ++i) g.solid += sr[i] * sr[i] * sr[i] * g.omega[real[i]] / 3.0;
  return g;
}

// A cell is a pore when it is finite, has at most three wall vertices and no two walls on
// the same axis (such cells lie outside the box in the infinite-radius limit).
bool is_pore_cell(const std::array<std::int32_t, 4>& ids) {
  int axes_seen = 0, n_face = 0;
  for (const auto id : ids) {
    if (!is_face_vertex(id)) continue;
    const int axis = face_of_vertex(id) / 2;
    if (axes_seen & (1 << axis)) return false;
    axes_seen |= 1 << axis;
    ++n_face;
  }
  return n_face <= 3;
}

void validate_input(const std::vector<Vec3>& positions, const std::vector<double>& radii,
                    const Vec3& lo, const Vec3& hi, const PoreNetworkSettings& s) {
  const std::string where = "build_pore_network";
  if (positions.empty()) fail("", where, "an empty packing (0 particles)", "at least 1 particle");
  if (positions.size() != radii.size())
    fail("", where, std::to_string(positions.size()) + " positions and " + std::to_string(radii.size()) + " radii",
         "one radius per position");
  for (int a = 0; a < 3; ++a)
    if (!(hi[a] > lo[a]) || !std::isfinite(lo[a]) || !std::isfinite(hi[a]))
      fail("", where, "box axis " + std::to_string(a) + " from " + std::to_string(lo[a]) + " to " + std::to_string(hi[a]),
           "box_hi > box_lo, finite");
  if (!(s.fictitious_radius_factor >= 10.0))
    fail("", where + ": fictitious_radius_factor", std::to_string(s.fictitious_radius_factor), ">= 10");
  if (!(s.wall_circle_factor >= 10.0))
    fail("", where + ": wall_circle_factor", std::to_string(s.wall_circle_factor), ">= 10");
  if (s.wall_throat_radius != WallThroatRadius::ms_p && s.wall_throat_radius != WallThroatRadius::inscribed)
    fail("", where + ": wall_throat_radius", std::to_string(static_cast<int>(s.wall_throat_radius)), "ms_p or inscribed");
  for (std::size_t i = 0; i < radii.size(); ++i) {
    if (!(radii[i] > 0.0) || !std::isfinite(radii[i]))
      fail("", where + ": particle " + std::to_string(i), "radius " + std::to_string(radii[i]), "finite radius > 0");
    for (int a = 0; a < 3; ++a)
      if (!(positions[i][a] >= lo[a] && positions[i][a] <= hi[a]))
        fail("", where + ": particle " + std::to_string(i),
             "centre coordinate " + std::to_string(a) + " = " + std::to_string(positions[i][a]),
             "inside the box [" + std::to_string(lo[a]) + ", " + std::to_string(hi[a]) + "]");
  }
}

// Geometry of throat t from its vertices and its two pores' centres: length, and for an open
// facet its area, normal (from pore 0 to pore 1), sphere sectors, meniscus shares and (with
// radii) the inscribed and MS-P entry radii. Overwrites every field it owns, so a throat may
// be recomputed in place after a move (a closed facet: area 0, sectors 0, normal e_z).
// keep_side (a move): the normal keeps the side of the one it replaces instead of following
// the pore centres, so that it stays consistent with the force factors of a neighbour pore
// that is not recomputed (a centre crosses the facet exactly when a sliver turns over).
void throat_geometry(PoreNetwork& net, std::int32_t t, const Context& ctx, bool with_radii, bool keep_side = false) {
  const PoreNetworkSettings& settings = ctx.settings;
  const FacetGeom fg = facet_geometry(net.throat_vertex[t], ctx, with_radii);
  const Vec3 d = net.pore_centre[net.throat_pores[t][1]] - net.pore_centre[net.throat_pores[t][0]];
  net.throat_length[t] = d.norm();
  const bool factors = settings.compute_force_factors;
  if (fg.closed) {
    net.throat_area[t] = 0.0;
    net.throat_normal[t] = Vec3::UnitZ();
    net.throat_sector_area[t] = {0.0, 0.0, 0.0};
    if (factors) net.throat_meniscus_area[t] = {0.0, 0.0, 0.0};
    return;
  }
  const Vec3 side = keep_side ? net.throat_normal[t] : d;
  net.throat_normal[t] = fg.normal.dot(side) < 0.0 ? Vec3(-fg.normal) : fg.normal;
  net.throat_area[t] = fg.area;
  net.throat_sector_area[t] = fg.sector;
  if (with_radii) {
    const auto radii_t = pore_detail::throat_radii(fg.circle_centre, fg.circle_radius,
                                                   settings.msp_rel_tolerance, settings.msp_max_iterations);
    const auto& v = net.throat_vertex[t];
    const bool wall = is_face_vertex(v[0]) || is_face_vertex(v[1]) || is_face_vertex(v[2]);
    net.throat_radius[t] = radii_t.inscribed;
    net.throat_entry_radius[t] =
        wall && settings.wall_throat_radius == WallThroatRadius::inscribed ? radii_t.inscribed : radii_t.entry;
  }
  if (factors) {
    net.throat_meniscus_area[t] = {0.0, 0.0, 0.0};
    const double lsum = fg.line[0] + fg.line[1] + fg.line[2];
    if (lsum > 0.0)
      for (int k = 0; k < 3; ++k)
        if (!is_face_vertex(net.throat_vertex[t][k]))
          net.throat_meniscus_area[t][k] = fg.area * fg.line[k] / lsum;
  }
}

// Force factors of pore p: Σ over its facets through each sphere of (sector area) × (outward
// normal). Throat facets reuse the throat's geometry, so both sides cancel exactly; facets
// towards a non-pore cell (outside the box closure) are computed here.
void pore_force_factors(PoreNetwork& net, std::int32_t p, const Context& ctx) {
  const auto& ids = net.pore_vertex[p];
  auto slot_of = [&](std::int32_t id) {
    for (int s = 0; s < 4; ++s)
      if (ids[s] == id) return s;
    return -1;
  };
  auto& ff = net.pore_force_factor[p];
  ff = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  for (int j = 0; j < 4; ++j) {
    const std::int32_t t = net.pore_facet_throat[p][j];
    if (t >= 0) {
      const Vec3 nout = net.throat_pores[t][0] == p ? net.throat_normal[t] : Vec3(-net.throat_normal[t]);
      for (int k = 0; k < 3; ++k) {
        const std::int32_t id = net.throat_vertex[t][k];
        if (!is_face_vertex(id)) ff[slot_of(id)] += net.throat_sector_area[t][k] * nout;
      }
      continue;
    }
    const std::array<int, 3> slot = {(j + 1) % 4, (j + 2) % 4, (j + 3) % 4};
    const std::array<std::int32_t, 3> fids = {ids[slot[0]], ids[slot[1]], ids[slot[2]]};
    const FacetGeom fg = facet_geometry(fids, ctx, false);
    if (fg.closed) continue;
    Vec3 nout = fg.normal;
    if (nout.dot(fg.point - net.pore_centre[p]) < 0.0) nout = -nout;
    for (int k = 0; k < 3; ++k)
      if (!is_face_vertex(fids[k])) ff[slot[k]] += fg.sector[k] * nout;
  }
}

// The six box faces as walls, and the fictitious sphere centre of each (build and move).
Context make_context(const std::vector<Vec3>& positions, const std::vector<double>& radii, const Vec3& box_lo,
                     const Vec3& box_hi, const PoreNetworkSettings& settings) {
  Context ctx{&positions, &radii, {}, settings};
  for (int f = 0; f < 6; ++f) {
    const int axis = f / 2;
    const bool is_min = (f % 2) == 0;
    ctx.wall[f] = Wall{axis, is_min ? box_lo[axis] : box_hi[axis], is_min ? 1.0 : -1.0};
  }
  return ctx;
}
double fictitious_radius(const Vec3& box_lo, const Vec3& box_hi, const PoreNetworkSettings& settings) {
  return settings.fictitious_radius_factor * (box_hi - box_lo).maxCoeff();
}
Vec3 fictitious_centre(const Context& ctx, int f, const Vec3& box_lo, const Vec3& box_hi, double rf) {
  Vec3 c = 0.5 * (box_lo + box_hi);
  c[ctx.wall[f].axis] = ctx.wall[f].pos;
  c += rf * ctx.wall[f].outward();
  return c;
}

}  // namespace

PoreNetwork build_pore_network(const std::vector<Vec3>& positions, const std::vector<double>& radii,
                               const Vec3& box_lo, const Vec3& box_hi, const PoreNetworkSettings& settings) {
  validate_input(positions, radii, box_lo, box_hi, settings);
  PoreNetwork net;
  const auto n = static_cast<std::int32_t>(positions.size());
  net.n_particles = n;
  net.box_lo = box_lo;
  net.box_hi = box_hi;
  const Context ctx = make_context(positions, radii, box_lo, box_hi, settings);

  // Triangulate: spheres (weight r²) and the six fictitious spheres closing the box
  using Clock = std::chrono::steady_clock;
  auto seconds_since = [](Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  auto t_stage = Clock::now();
  auto tri = std::make_shared<detail::Triangulation>();
  {
    std::vector<std::pair<WPoint, std::int32_t>> pts;
    pts.reserve(positions.size() + 6);
    for (std::int32_t i = 0; i < n; ++i) {
      const Vec3& p = positions[i];
      pts.emplace_back(WPoint(BPoint(p.x(), p.y(), p.z()), radii[i] * radii[i]), i);
    }
    const double rf = fictitious_radius(box_lo, box_hi, settings);
    for (int f = 0; f < 6; ++f) {
      const Vec3 c = fictitious_centre(ctx, f, box_lo, box_hi, rf);
      pts.emplace_back(WPoint(BPoint(c.x(), c.y(), c.z()), rf * rf), face_vertex_id(f));
    }
    tri->rt.insert(pts.begin(), pts.end());
  }
  RT& rt = tri->rt;
  net.timings.triangulation = seconds_since(t_stage);
  t_stage = Clock::now();

  // Hidden particles (not vertices of the regular triangulation)
  {
    std::vector<std::uint8_t> present(static_cast<std::size_t>(n), 0);
    tri->particle_vertex.assign(static_cast<std::size_t>(n), RT::Vertex_handle());
    for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end(); ++v)
      if (v->info() >= 0) { present[v->info()] = 1; tri->particle_vertex[v->info()] = v; }
    for (std::int32_t i = 0; i < n; ++i)
      if (!present[i]) net.hidden_particles.push_back(i);
  }

  // Classify cells into pores (iteration order of CGAL: deterministic for a given input)
  auto& pore_cell = tri->pore_cell;
  for (auto c = rt.all_cells_begin(); c != rt.all_cells_end(); ++c) c->info() = -1;
  for (auto c = rt.finite_cells_begin(); c != rt.finite_cells_end(); ++c) {
    std::array<std::int32_t, 4> ids{};
    for (int k = 0; k < 4; ++k) ids[k] = c->vertex(k)->info();
    if (!is_pore_cell(ids)) continue;
    c->info() = static_cast<std::int32_t>(net.pore_vertex.size());
    net.pore_vertex.push_back(ids);
    pore_cell.push_back(c);
  }
  const auto n_pores = static_cast<std::int32_t>(net.pore_vertex.size());
  if (n_pores == 0) fail("", "build_pore_network", "no pore in the triangulation", "at least one pore");

  // Pore geometry
  net.pore_volume.assign(n_pores, 0.0);
  net.pore_radius.assign(n_pores, 0.0);
  net.pore_centre.assign(n_pores, Vec3::Zero());
  net.pore_faces.assign(n_pores, 0);
  net.pore_wall_area.assign(n_pores, {0.0, 0.0, 0.0, 0.0});
  const bool sizes = settings.compute_pore_sizes;
  net.has_pore_sizes = sizes;
  std::vector<std::array<double, 4>> omega(sizes ? n_pores : 0);
  const bool par = settings.parallel_geometry;
#pragma omp parallel for schedule(static) if (par)
  for (std::int32_t p = 0; p < n_pores; ++p) {
    const PoreGeom g = pore_geometry_of(net.pore_vertex[p], ctx, sizes);
    net.pore_volume[p] = g.region - g.solid;
    net.pore_radius[p] = g.radius;
    net.pore_centre[p] = g.centre;
    net.pore_faces[p] = g.faces;
    net.pore_wall_area[p] = g.wall_area;
    if (sizes) omega[p] = g.omega;
  }

  // Wall caps: a sphere crossing a wall lost the cap beyond it; its r³Ω/3 sectors counted it,
  // so give each cell touching (sphere, wall) back its solid-angle share of the cap
  if (sizes) {
    std::vector<double> omega_sum(static_cast<std::size_t>(n) * 6, 0.0);
    auto crosses = [&](std::int32_t i, int f) { return ctx.wall[f].height(positions[i]) < radii[i]; };
    for (std::int32_t p = 0; p < n_pores; ++p) {
      const auto& ids = net.pore_vertex[p];
      if (!net.pore_faces[p]) continue;
      for (int s = 0; s < 4; ++s) {
        if (is_face_vertex(ids[s])) continue;
        for (int f = 0; f < 6; ++f)
          if ((net.pore_faces[p] & face_bit(f)) && crosses(ids[s], f)) omega_sum[ids[s] * 6 + f] += omega[p][s];
      }
    }
    for (std::int32_t p = 0; p < n_pores; ++p) {
      const auto& ids = net.pore_vertex[p];
      if (!net.pore_faces[p]) continue;
      for (int s = 0; s < 4; ++s) {
        if (is_face_vertex(ids[s])) continue;
        for (int f = 0; f < 6; ++f) {
          if (!(net.pore_faces[p] & face_bit(f)) || !crosses(ids[s], f)) continue;
          const double sum = omega_sum[ids[s] * 6 + f];
          if (sum > 0.0)
            net.pore_volume[p] += cap_volume(radii[ids[s]], ctx.wall[f].height(positions[ids[s]])) * omega[p][s] / sum;
        }
      }
    }
  }
  // Overlaps are not corrected (as in YADE); never let a volume go negative
  if (sizes) {
    for (auto& v : net.pore_volume) v = std::max(0.0, v);
  } else {
    std::fill(net.pore_volume.begin(), net.pore_volume.end(), std::numeric_limits<double>::quiet_NaN());
    std::fill(net.pore_radius.begin(), net.pore_radius.end(), std::numeric_limits<double>::quiet_NaN());
  }


  net.timings.pore_geometry = seconds_since(t_stage);
  t_stage = Clock::now();

  // Throats: facets between two pores, each listed once from its lower-index pore (CGAL's
  // facet iterator picks the side by memory address, which is not reproducible)
  std::vector<std::pair<RT::Cell_handle, int>> facets;
  for (std::int32_t p = 0; p < n_pores; ++p) {
    const auto c = pore_cell[p];
    for (int i = 0; i < 4; ++i)
      if (c->neighbor(i)->info() > p) facets.emplace_back(c, i);
  }
  // Facet j of pore p (opposite its vertex j) -> throat, -1 towards a non-pore
  auto& pore_facet_throat = net.pore_facet_throat;
  pore_facet_throat.assign(n_pores, {-1, -1, -1, -1});
  for (std::int32_t t = 0; t < static_cast<std::int32_t>(facets.size()); ++t) {
    const auto [c, i] = facets[t];
    const auto nb = c->neighbor(i);
    pore_facet_throat[c->info()][i] = t;
    pore_facet_throat[nb->info()][nb->index(c)] = t;
  }
  net.throat_sector_area.assign(facets.size(), {0.0, 0.0, 0.0});
  const auto n_throats = static_cast<std::int32_t>(facets.size());
  net.throat_pores.resize(n_throats);
  net.throat_vertex.resize(n_throats);
  const bool with_radii = settings.compute_throat_radii;
  const double no_radius = with_radii ? 0.0 : std::numeric_limits<double>::quiet_NaN();
  net.has_throat_radii = with_radii;
  net.throat_radius.assign(n_throats, no_radius);
  net.throat_entry_radius.assign(n_throats, no_radius);
  net.throat_area.assign(n_throats, 0.0);
  net.throat_normal.assign(n_throats, Vec3::UnitZ());
  net.throat_length.assign(n_throats, 0.0);
  if (settings.compute_force_factors) net.throat_meniscus_area.assign(n_throats, {0.0, 0.0, 0.0});
  for (std::int32_t t = 0; t < n_throats; ++t) {
    const auto [c, i] = facets[t];
    net.throat_pores[t] = {c->info(), c->neighbor(i)->info()};
    net.throat_vertex[t] = {c->vertex((i + 1) % 4)->info(), c->vertex((i + 2) % 4)->info(),
                            c->vertex((i + 3) % 4)->info()};
  }
#pragma omp parallel for schedule(dynamic, 256) if (par)
  for (std::int32_t t = 0; t < n_throats; ++t) throat_geometry(net, t, ctx, with_radii);

  // Force factors: Σ over the pore's facets through each sphere of (sector area) × (outward
  // normal); throat facets reuse the throat's geometry, so both sides cancel exactly
  if (settings.compute_force_factors) {
    net.pore_force_factor.resize(n_pores);
#pragma omp parallel for schedule(static) if (par)
    for (std::int32_t p = 0; p < n_pores; ++p) pore_force_factors(net, p, ctx);
  }
  net.timings.throat_geometry = seconds_since(t_stage);
  // CSR adjacency pore -> throats
  net.pore_throat_offset.assign(n_pores + 1, 0);
  for (const auto& tp : net.throat_pores) { ++net.pore_throat_offset[tp[0] + 1]; ++net.pore_throat_offset[tp[1] + 1]; }
  for (std::int32_t p = 0; p < n_pores; ++p) net.pore_throat_offset[p + 1] += net.pore_throat_offset[p];
  net.pore_throat.assign(net.pore_throat_offset[n_pores], 0);
  {
    std::vector<std::int32_t> fill(net.pore_throat_offset.begin(), net.pore_throat_offset.end() - 1);
    for (std::int32_t t = 0; t < n_throats; ++t) {
      net.pore_throat[fill[net.throat_pores[t][0]]++] = t;
      net.pore_throat[fill[net.throat_pores[t][1]]++] = t;
    }
  }
  net.triangulation = std::move(tri);
  return net;
}

bool move_pore_network(PoreNetwork& net, const std::vector<Vec3>& positions, const std::vector<double>& radii,
                       const Vec3& box_lo, const Vec3& box_hi, const std::vector<std::uint8_t>& moved,
                       const PoreNetworkSettings& settings, PoreMoveChanges* changes) {
  const std::string where = "move_pore_network";
  if (changes) {
    changes->pores.clear();
    changes->throats.clear();
  }
  const auto n = static_cast<std::size_t>(net.n_particles);
  if (positions.size() != n || radii.size() != n || moved.size() != n)
    fail("", where, std::to_string(positions.size()) + " positions, " + std::to_string(radii.size()) + " radii, " +
         std::to_string(moved.size()) + " moved flags", std::to_string(n) + " of each (the network's particles)");
  if (!settings.compute_force_factors || net.pore_force_factor.size() != net.pore_vertex.size() ||
      net.pore_facet_throat.size() != net.pore_vertex.size())
    fail("", where, "a network without force factors", "one built with compute_force_factors");
  for (int a = 0; a < 3; ++a)
    if (!(box_hi[a] > box_lo[a])) return false;
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a)
      if (!(positions[i][a] >= box_lo[a] && positions[i][a] <= box_hi[a])) return false;  // left the box
  const Context ctx = make_context(positions, radii, box_lo, box_hi, settings);
  // Box faces that moved: their pores are recomputed like those of a moved particle
  std::array<bool, 6> face_moved{};
  for (int f = 0; f < 6; ++f)
    face_moved[f] = ctx.wall[f].pos != (f % 2 == 0 ? net.box_lo : net.box_hi)[f / 2];
  const double rf = fictitious_radius(box_lo, box_hi, settings);
  std::array<BPoint, 6> fict;
  for (int f = 0; f < 6; ++f) {
    const Vec3 c = fictitious_centre(ctx, f, box_lo, box_hi, rf);
    fict[f] = BPoint(c.x(), c.y(), c.z());
  }
  auto point_of = [&](std::int32_t id) {
    if (is_face_vertex(id)) return fict[face_of_vertex(id)];
    const Vec3& x = positions[id];
    return BPoint(x.x(), x.y(), x.z());
  };
  auto affected = [&](const std::array<std::int32_t, 4>& ids) {
    for (const auto id : ids)
      if (is_face_vertex(id) ? face_moved[face_of_vertex(id)] : moved[id] != 0) return true;
    return false;
  };
  // Every pore cell must stay positively oriented (exact predicate; CGAL's cells are), else
  // the cells no longer tile the box and the caller triangulates afresh. Checked on all
  // pores, not only the affected ones: a cell may turn over under moves below its
  // vertices' thresholds only if it is flat, and such a sliver is where a flip would go.
  // A sliver of four particles may turn over by move_flip_tolerance (pore_network.hpp)
  auto flip_within_tolerance = [&](const std::array<std::int32_t, 4>& ids) {
    if (!(settings.move_flip_tolerance > 0.0)) return false;
    for (const auto id : ids)
      if (is_face_vertex(id)) return false;
    const Vec3 &a = positions[ids[0]], &b = positions[ids[1]], &c = positions[ids[2]], &d = positions[ids[3]];
    double L2 = 0.0;
    for (const Vec3& e : {Vec3(b - a), Vec3(c - a), Vec3(d - a), Vec3(c - b), Vec3(d - b), Vec3(d - c)})
      L2 = std::max(L2, e.squaredNorm());
    const double six_v = (b - a).dot((c - a).cross(d - a));
    return six_v >= -settings.move_flip_tolerance * L2 * std::sqrt(L2);
  };
  const auto n_pores = net.n_pores();
  bool valid = true;
  std::int32_t turned = 0;
#pragma omp parallel for schedule(static) reduction(&& : valid) reduction(+ : turned) if (n_pores > 100000)
  for (std::int32_t p = 0; p < n_pores; ++p) {
    const auto& ids = net.pore_vertex[p];
    if (CGAL::orientation(point_of(ids[0]), point_of(ids[1]), point_of(ids[2]), point_of(ids[3])) == CGAL::POSITIVE)
      continue;
    if (flip_within_tolerance(ids)) ++turned;
    else valid = false;
  }
  if (!valid) return false;
  net.n_turned_cells = turned;

  // The moved network has the sizes of no position: mark them absent, as a forces-only build
  if (net.has_pore_sizes) {
    std::fill(net.pore_volume.begin(), net.pore_volume.end(), std::numeric_limits<double>::quiet_NaN());
    std::fill(net.pore_radius.begin(), net.pore_radius.end(), std::numeric_limits<double>::quiet_NaN());
    net.has_pore_sizes = false;
  }
  if (net.has_throat_radii) {
    std::fill(net.throat_radius.begin(), net.throat_radius.end(), std::numeric_limits<double>::quiet_NaN());
    std::fill(net.throat_entry_radius.begin(), net.throat_entry_radius.end(), std::numeric_limits<double>::quiet_NaN());
    net.has_throat_radii = false;
  }
  net.box_lo = box_lo;
  net.box_hi = box_hi;
  net.moved = true;

  // Pores with a moved vertex, then every throat of theirs (a throat's normal and length
  // follow its pores' centres), then the force factors of those pores
  std::vector<std::int32_t> pores, throats;
  std::vector<std::uint8_t> pore_hit(static_cast<std::size_t>(n_pores), 0);
  for (std::int32_t p = 0; p < n_pores; ++p)
    if (affected(net.pore_vertex[p])) {
      pore_hit[p] = 1;
      pores.push_back(p);
    }
  for (std::int32_t t = 0; t < net.n_throats(); ++t)
    if (pore_hit[net.throat_pores[t][0]] || pore_hit[net.throat_pores[t][1]]) throats.push_back(t);
  const auto np = static_cast<std::int64_t>(pores.size()), nt = static_cast<std::int64_t>(throats.size());
  const bool par = settings.parallel_geometry;
#pragma omp parallel for schedule(static) if (par && np > 20000)
  for (std::int64_t k = 0; k < np; ++k) {
    const std::int32_t p = pores[k];
    const PoreGeom g = pore_geometry_of(net.pore_vertex[p], ctx, false);
    net.pore_centre[p] = g.centre;
    net.pore_wall_area[p] = g.wall_area;
  }
#pragma omp parallel for schedule(dynamic, 256) if (par && nt > 20000)
  for (std::int64_t k = 0; k < nt; ++k) throat_geometry(net, throats[k], ctx, false, true);
#pragma omp parallel for schedule(static) if (par && np > 20000)
  for (std::int64_t k = 0; k < np; ++k) pore_force_factors(net, pores[k], ctx);
  if (changes) {
    changes->pores = std::move(pores);
    changes->throats = std::move(throats);
  }
  return true;
}

std::int32_t locate_pore(const PoreNetwork& network, const Vec3& point) {
  if (!network.triangulation) return -1;
  for (int a = 0; a < 3; ++a)
    if (!(point[a] >= network.box_lo[a] && point[a] <= network.box_hi[a])) return -1;
  const RT& rt = network.triangulation->rt;
  const auto c = rt.locate(WPoint(BPoint(point.x(), point.y(), point.z()), 0.0));
  if (rt.is_infinite(c)) return -1;
  return c->info();
}

namespace detail {
namespace {
// Open-addressing table: pore of `net` by its (sorted) vertex set. Its arrays are kept
// per thread between calls (a transfer follows every forces-only rebuild: fresh
// half-megabyte arrays each time cost page faults).
class PoreByVertices {
 public:
  explicit PoreByVertices(const PoreNetwork& net) : key_(buffers().key), pore_(buffers().pore) {
    std::size_t cap = 16;
    while (cap < 2 * net.pore_vertex.size()) cap *= 2;
    mask_ = cap - 1;
    key_.resize(cap);
    pore_.assign(cap, -1);
    for (std::int32_t p = 0; p < static_cast<std::int32_t>(net.pore_vertex.size()); ++p) {
      const auto k = sorted(net.pore_vertex[static_cast<std::size_t>(p)]);
      std::size_t s = slot(k);
      while (pore_[s] >= 0) s = (s + 1) & mask_;  // vertex sets of pores are distinct
      key_[s] = k;
      pore_[s] = p;
    }
  }
  std::int32_t find(const std::array<std::int32_t, 4>& ids) const {
    const auto k = sorted(ids);
    for (std::size_t s = slot(k);; s = (s + 1) & mask_) {
      if (pore_[s] < 0) return -1;
      if (key_[s] == k) return pore_[s];
    }
  }

 private:
  static std::array<std::int32_t, 4> sorted(std::array<std::int32_t, 4> a) {
    auto cswap = [&](int i, int j) { if (a[j] < a[i]) std::swap(a[i], a[j]); };
    cswap(0, 1); cswap(2, 3); cswap(0, 2); cswap(1, 3); cswap(1, 2);
    return a;
  }
  std::size_t slot(const std::array<std::int32_t, 4>& k) const {
    std::uint64_t h = 0x9E3779B97F4A7C15ull;
    for (const std::int32_t v : k) h = (h ^ static_cast<std::uint32_t>(v)) * 0xBF58476D1CE4E5B9ull;
    return static_cast<std::size_t>(h ^ (h >> 31)) & mask_;
  }
  struct Buffers {
    std::vector<std::array<std::int32_t, 4>> key;
    std::vector<std::int32_t> pore;
  };
  static Buffers& buffers() {
    thread_local Buffers b;
    return b;
  }
  std::size_t mask_ = 0;
  std::vector<std::array<std::int32_t, 4>>& key_;
  std::vector<std::int32_t>& pore_;
};
}  // namespace

// Batch point location. Walks only read the triangulation and each start depends on i
// alone, so they may run in parallel and the result does not depend on the thread count.
// Only large batches do: ~0.2 us per walk, and on a loaded machine a short parallel region
// costs more in waiting for a descheduled thread than it saves (measured: 2.7x slower at
// 5.7e3 pores).
std::vector<std::int32_t> locate_pore_centres(const PoreNetwork& network, const PoreNetwork& new_net) {
  const std::vector<Vec3>& points = new_net.pore_centre;
  std::vector<std::int32_t> out(points.size(), -1);
  if (!network.triangulation) return out;
  const RT& rt = network.triangulation->rt;
  const auto& pv = network.triangulation->particle_vertex;
  const auto& pc = network.triangulation->pore_cell;
  const PoreByVertices old_pore(network);
  const auto n = static_cast<std::int64_t>(points.size());
#pragma omp parallel for schedule(dynamic, 4096) if (n > 100000)
  for (std::int64_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Vec3& p = points[i];
    bool in_box = true;
    for (int a = 0; a < 3; ++a) in_box &= p[a] >= network.box_lo[a] && p[a] <= network.box_hi[a];
    if (!in_box) continue;
    const auto& ids = new_net.pore_vertex[i];
    RT::Cell_handle hint;
    const std::int32_t o = old_pore.find(ids);
    if (o >= 0 && network.moved) {
      out[i] = o;  // the same four grains: the same pore (its cell was moved off the triangulation)
      continue;
    }
    if (o >= 0 && static_cast<std::size_t>(o) < pc.size()) {
      hint = pc[static_cast<std::size_t>(o)];
    } else {
      for (const auto v : ids)
        if (!is_face_vertex(v) && static_cast<std::size_t>(v) < pv.size() && pv[v] != RT::Vertex_handle()) {
          hint = pv[v]->cell();
          break;
        }
    }
    const auto c = rt.locate(WPoint(BPoint(p.x(), p.y(), p.z()), 0.0), hint);
    out[i] = rt.is_infinite(c) ? -1 : c->info();
  }
  return out;
}
}  // namespace detail

}  // namespace drilos::core
