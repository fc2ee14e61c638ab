// Matrix and coating generation (docs/physics.md §1, seed paper §2.1), all geometric:
//  1. one template aggregate per class: primaries placed at random in the spherical shell,
//     relaxed, then compacted by a shrinking spherical wall until they jam;
//  2. aggregate sites (spheres of the two diameters) placed at random in a loose box and
//     compacted by shrinking box walls until they jam;
//  3. each site replaced by a randomly rotated copy of its template;
//  4. the assembly compressed: aggregate centres moved affinely towards the box centre
//     with the walls, primaries then relaxed (template contacts tethered, so aggregates
//     deform but stay whole), until the porosity of the central crop box reaches the
//     target;
//  5. the crop: primaries whose centre lies in the central box are kept, in walls first
//     widened to hold them whole and then closed on the crop box (the faces are the DEM's
//     walls), so no sphere is cut and porosity = 1 - Σ V / V_box exactly;
//  6. bonds within each aggregate (detect_bonds), then the particles relabelled in spatial
//     order (sort_spatially: layers from the top down; neighbours close in memory).
// The coating slab: N = (1 - porosity) V_slab / V_primary primaries at random in a taller
// box, compressed down to the slab thickness by a flat top wall, or (conform) by the matrix
// itself lowered as a rough rigid piston, so that the coating also fills the relief of the
// matrix's cut bottom face at its porosity, as a coating grown on the burrow wall does.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include <Eigen/Geometry>

#include "drilos/base/error.hpp"
#include "drilos/base/random.hpp"
#include "drilos/core/packing.hpp"
#include "pairs.hpp"
#include "relax.hpp"

namespace drilos::core {
namespace {

using detail::Container;
using detail::Relaxer;

// Independent random streams derived from the seed
enum Stream : std::uint64_t {
  kStreamSites = 1,
  kStreamTemplateCoarse = 2,
  kStreamTemplateFine = 3,
  kStreamRotations = 4,
  kStreamMatrixBonds = 5,
  kStreamCoating = 6,
  kStreamCoatingBonds = 7,
  kStreamInterfaceBonds = 8,
  kStreamCoatingFill = 9,
};

constexpr double kLooseFraction = 0.25;  // [-] solid fraction of the random initial placements
constexpr double kLooseToleranceFactor = 10.0;  // [-] overlap tolerance of intermediate steps / final
constexpr std::int64_t kFinalSweepFactor = 10;  // [-] sweeps of a final relaxation / max_sweeps

double sphere_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

Vec3 random_in_ball(Rng& rng, double radius) {
  for (;;) {
    const Vec3 p(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    if (p.squaredNorm() <= 1.0) return radius * p;
  }
}

// Uniform random rotation (Shoemake 1992, "Uniform random rotations")
Eigen::Matrix3d random_rotation(Rng& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const double t2 = 2.0 * std::numbers::pi * u2, t3 = 2.0 * std::numbers::pi * u3;
  const Eigen::Quaterniond q(b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3));
  return q.normalized().toRotationMatrix();
}

void check_settings(const PackingSettings& s) {
  auto bad = [](const std::string& key, const std::string& what) {
    fail("packing settings", "key '" + key + "'", what, "");
  };
  for (const auto& [name, c] : {std::pair{"coarse", s.coarse}, std::pair{"fine", s.fine}}) {
    const std::string p = std::string("packing.") + name + ".";
    if (!(c.diameter > 0 && c.primary_diameter > 0 && c.primary_diameter < c.diameter))
      bad(p + "primary_diameter", "needs 0 < primary_diameter < diameter");
    if (c.n_primaries < 1 || c.n_sites < 0) bad(p + "n_sites", "needs n_primaries >= 1 and n_sites >= 0");
    if (static_cast<double>(c.n_primaries) * std::pow(c.primary_diameter / c.diameter, 3) > 0.6 * (1.0 + 1e-12))
      bad(p + "n_primaries", "too many primaries for the shell (solid fraction > 0.6)");
  }
  if (s.coarse.n_sites + s.fine.n_sites < 1) bad("packing.fine.n_sites", "no aggregate site at all");
  if (!(s.porosity >= 0.3 && s.porosity < 1.0)) bad("packing.porosity", "needs 0.3 <= porosity < 1");
  if (!(s.crop_fraction > 0.0 && s.crop_fraction <= 1.0)) bad("packing.crop_fraction", "needs (0, 1]");
}

// Template aggregate: primary centres relative to the cluster centroid [m]
std::vector<Vec3> make_template(const AggregateClassSettings& c, const CompactionSettings& num,
                                std::uint64_t seed) {
  Rng rng(seed);
  const double r = 0.5 * c.primary_diameter, shell = 0.5 * c.diameter;
  std::vector<Vec3> x(static_cast<std::size_t>(c.n_primaries));
  for (auto& p : x) p = random_in_ball(rng, shell - r);
  const std::vector<double> rad(x.size(), r);
  Container ball{.kind = Container::kSphere, .centre = Vec3::Zero(), .radius = shell};
  detail::compact_to_jamming(x, rad, ball, num.overlap_tolerance, num.max_sweeps, 0.02, 1e-3);
  Vec3 mean = Vec3::Zero();
  for (const auto& p : x) mean += p;
  mean /= static_cast<double>(x.size());
  for (auto& p : x) p -= mean;
  return x;
}

double crop_solid_volume(const std::vector<Vec3>& x, const std::vector<double>& r, const Vec3& lo,
                         const Vec3& hi) {
  double v = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if ((x[i].array() >= lo.array()).all() && (x[i].array() < hi.array()).all()) v += sphere_volume(r[i]);
  return v;
}

// One compression step: every aggregate moves rigidly with the affine field x → mid + sc (x −
// mid) of its centroid (loose primaries, aggregate < 0, move with their own position)
void affine_aggregate_step(std::vector<Vec3>& x, const std::vector<std::int32_t>& agg, std::size_t n_agg,
                           const Container& box, double sc) {
  std::vector<Vec3> centroid(n_agg, Vec3::Zero());
  std::vector<double> count(n_agg, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i)
    if (agg[i] >= 0) {
      centroid[static_cast<std::size_t>(agg[i])] += x[i];
      count[static_cast<std::size_t>(agg[i])] += 1.0;
    }
  const Vec3 mid = 0.5 * (box.lo + box.hi);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Vec3 c = agg[i] >= 0 ? Vec3(centroid[static_cast<std::size_t>(agg[i])] / count[static_cast<std::size_t>(agg[i])]) : x[i];
    x[i] += (sc - 1.0) * (c - mid);
  }
}

}  // namespace

Packing generate_matrix(const PackingSettings& s) {
  check_settings(s);
  const auto& num = s.compaction;
  const AggregateClassSettings* cls[2] = {&s.coarse, &s.fine};

  // 1. Templates, one per class
  std::vector<Vec3> tmpl[2];
  for (int k = 0; k < 2; ++k)
    if (cls[k]->n_sites > 0)
      tmpl[k] = make_template(*cls[k], num, derive_seed(s.seed, k == 0 ? kStreamTemplateCoarse : kStreamTemplateFine));

  // 2. Sites: random in a loose cube, then jammed by the shrinking walls
  const std::size_t n_sites = static_cast<std::size_t>(s.coarse.n_sites + s.fine.n_sites);
  std::vector<double> site_r(n_sites);
  std::vector<std::int32_t> site_class(n_sites);
  double site_volume = 0.0;
  for (std::size_t i = 0; i < n_sites; ++i) {
    site_class[i] = i < static_cast<std::size_t>(s.coarse.n_sites) ? 0 : 1;
    site_r[i] = 0.5 * cls[site_class[i]]->diameter;
    site_volume += sphere_volume(site_r[i]);
  }
  double edge = std::cbrt(site_volume / kLooseFraction);
  edge = std::max(edge, 2.0 * s.coarse.diameter * (s.coarse.n_sites > 0 ? 1.0 : 0.0) + 2.0 * s.fine.diameter);
  Container box{.kind = Container::kBox, .lo = Vec3::Zero(), .hi = Vec3::Constant(edge)};
  std::vector<Vec3> site_x(n_sites);
  {
    Rng rng(derive_seed(s.seed, kStreamSites));
    for (std::size_t i = 0; i < n_sites; ++i)
      for (int a = 0; a < 3; ++a) site_x[i][a] = rng.uniform(site_r[i], edge - site_r[i]);
  }
  box = detail::compact_to_jamming(site_x, site_r, box, num.overlap_tolerance, num.max_sweeps, 0.02, 1e-3);
  const double jammed_edge = box.hi[0] - box.lo[0];

  // 3. Primaries: a randomly rotated template copy at each site
  std::vector<Vec3> x;
  std::vector<double> r;
  std::vector<std::int32_t> agg;
  {
    Rng rng(derive_seed(s.seed, kStreamRotations));
    for (std::size_t i = 0; i < n_sites; ++i) {
      const int k = site_class[i];
      const Eigen::Matrix3d rot = random_rotation(rng);
      for (const auto& t : tmpl[k]) {
        x.push_back(site_x[i] + rot * t);
        r.push_back(0.5 * cls[k]->primary_diameter);
        agg.push_back(static_cast<std::int32_t>(i));
      }
    }
  }
  const std::size_t n = x.size();

  // 4. Compression of the whole assembly to the target porosity of the central crop
  auto crop_of = [&](const Container& b, Vec3& lo, Vec3& hi) {
    const Vec3 mid = 0.5 * (b.lo + b.hi), half = 0.5 * s.crop_fraction * (b.hi - b.lo);
    lo = mid - half;
    hi = mid + half;
  };
  auto crop_porosity = [&](const Container& b) {
    Vec3 lo, hi;
    crop_of(b, lo, hi);
    return 1.0 - crop_solid_volume(x, r, lo, hi) / (hi - lo).prod();
  };
  // Template contacts become tethers: aggregates deform but stay whole
  std::vector<std::pair<std::int32_t, std::int32_t>> tethers;
  {
    Packing assembly;
    assembly.position = x;
    assembly.radius = r;
    assembly.material.assign(n, kMatrix);
    assembly.aggregate = agg;
    detect_bonds(assembly, s.bond_gap, s.weibull_shape, 0);
    for (const auto& b : assembly.bonds) tethers.emplace_back(b.i, b.j);
  }
  Relaxer relaxer(&x, &r);
  relaxer.set_tethers(tethers);
  const std::size_t n_agg = n_sites;
  int step = 0;
  for (;; ++step) {
    const double phi = crop_porosity(box);
    if (std::abs(phi - s.porosity) <= num.porosity_tolerance) break;
    if (step > 2000)
      fail("packing", "compression", "porosity " + std::to_string(phi) + " after 2000 steps",
           "the target " + std::to_string(s.porosity) + " (raise compaction.porosity_tolerance or the porosity)");
    // Linear scale that would bring the crop to the target if nothing moved in or out
    const double want = std::cbrt((1.0 - phi) / (1.0 - s.porosity));
    const double sc = std::clamp(want, 1.0 - num.max_strain_step, 1.0 + num.max_strain_step);
    affine_aggregate_step(x, agg, n_agg, box, sc);
    box = detail::scaled(box, sc);
    relaxer.relax(box, num.max_sweeps, kLooseToleranceFactor * num.overlap_tolerance);
  }
  const double compressed_edge = box.hi[0] - box.lo[0];

  // 5. Crop: the primaries whose centre lies in the central box (their volume is the
  //    target solid volume), in walls first widened to hold them whole, then closed on
  //    the crop box in compression steps, then fully relaxed
  Vec3 lo, hi;
  crop_of(box, lo, hi);
  Packing p;
  std::vector<std::int32_t> new_id(n_agg, -1), new_index(n, -1);
  std::vector<std::int32_t> crop_agg;
  for (std::size_t i = 0; i < n; ++i) {
    if (!((x[i].array() >= lo.array()).all() && (x[i].array() < hi.array()).all())) continue;
    new_index[i] = static_cast<std::int32_t>(p.size());
    p.position.push_back(x[i] - lo);
    p.radius.push_back(r[i]);
    p.material.push_back(kMatrix);
    auto& id = new_id[static_cast<std::size_t>(agg[i])];
    if (id < 0) {
      id = static_cast<std::int32_t>(p.aggregate_class.size());
      p.aggregate_class.push_back(site_class[static_cast<std::size_t>(agg[i])]);
    }
    p.aggregate.push_back(id);
  }
  if (p.size() == 0) fail("packing", "crop", "no primary in the crop box", "a larger crop_fraction or more sites");
  p.box_lo = Vec3::Zero();
  p.box_hi = hi - lo;
  double overlap = 0.0;
  {
    std::vector<std::pair<std::int32_t, std::int32_t>> kept;
    for (const auto& [i, j] : tethers)
      if (new_index[static_cast<std::size_t>(i)] >= 0 && new_index[static_cast<std::size_t>(j)] >= 0)
        kept.emplace_back(new_index[static_cast<std::size_t>(i)], new_index[static_cast<std::size_t>(j)]);
    Relaxer crop_relaxer(&p.position, &p.radius);
    crop_relaxer.set_tethers(kept);
    const Container target{.kind = Container::kBox, .lo = p.box_lo, .hi = p.box_hi};
    double r_max = 0.0;
    for (double ri : p.radius) r_max = std::max(r_max, ri);
    const double crop_edge = p.box_hi.maxCoeff();
    Container walls = detail::scaled(target, (crop_edge + 2.0 * r_max) / crop_edge);
    crop_relaxer.relax(walls, num.max_sweeps, kLooseToleranceFactor * num.overlap_tolerance);
    while (walls.hi[0] - walls.lo[0] > crop_edge * (1.0 + 1e-12)) {
      const double sc = std::max(crop_edge / (walls.hi[0] - walls.lo[0]), 1.0 - num.max_strain_step);
      affine_aggregate_step(p.position, p.aggregate, p.aggregate_class.size(), walls, sc);
      walls = detail::scaled(walls, sc);
      crop_relaxer.relax(walls, num.max_sweeps, kLooseToleranceFactor * num.overlap_tolerance);
    }
    // Final relaxation without tethers: they would squeeze primaries caught between them
    crop_relaxer.set_tethers({});
    overlap = crop_relaxer.relax(target, kFinalSweepFactor * num.max_sweeps, num.final_overlap_tolerance);
    // A sphere still poking through a face is pushed in exactly (relaxation leftovers)
    for (std::size_t i = 0; i < p.size(); ++i)
      for (int a = 0; a < 3; ++a)
        p.position[i][a] = std::clamp(p.position[i][a], p.box_lo[a] + p.radius[i], p.box_hi[a] - p.radius[i]);
  }

  // 6. Bonds within aggregates; then the particles relabelled in spatial order
  detect_bonds(p, s.bond_gap, s.weibull_shape, derive_seed(s.seed, kStreamMatrixBonds));
  sort_spatially(p);
  p.preset = s.preset;
  p.seed = s.seed;
  std::ostringstream d;
  d << "matrix: " << s.coarse.n_sites << " coarse + " << s.fine.n_sites << " fine aggregates ("
    << n << " primaries) jammed in a " << jammed_edge << " m box, compressed in "
    << step << " steps to edge " << compressed_edge << " m, central crop " << s.crop_fraction
    << " of the edge; largest overlap after relaxation " << overlap << " x smaller radius";
  p.description = d.str();
  return p;
}

namespace {

// Volume of the relief of the matrix's bottom face open to a coating grain of radius rc [m³]:
// over a grid of `cell` edge, the height above the plane z = t to which a coating grain's
// centre can rise under the matrix grains (each grain dilated by rc), at most `d_max`
// (crevices narrower than a coating grain count nothing). `xm`: the lifted matrix.
double relief_volume(const std::vector<Vec3>& xm, const std::vector<double>& rm, const Vec3& size,
                     double t, double d_max, double rc) {
  const double cell = rc;
  const auto nx = static_cast<std::int64_t>(std::ceil(size[0] / cell));
  const auto ny = static_cast<std::int64_t>(std::ceil(size[1] / cell));
  std::vector<double> bottom(static_cast<std::size_t>(nx * ny), t + d_max);
  for (std::size_t i = 0; i < xm.size(); ++i) {
    const double ri = rm[i] + rc;
    if (xm[i].z() - ri >= t + d_max) continue;
    const auto i0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((xm[i].x() - ri) / cell)));
    const auto i1 = std::min<std::int64_t>(nx - 1, static_cast<std::int64_t>(std::floor((xm[i].x() + ri) / cell)));
    const auto j0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((xm[i].y() - ri) / cell)));
    const auto j1 = std::min<std::int64_t>(ny - 1, static_cast<std::int64_t>(std::floor((xm[i].y() + ri) / cell)));
    for (std::int64_t a = i0; a <= i1; ++a)
      for (std::int64_t b = j0; b <= j1; ++b) {
        const double dx = (static_cast<double>(a) + 0.5) * cell - xm[i].x();
        const double dy = (static_cast<double>(b) + 0.5) * cell - xm[i].y();
        const double h2 = ri * ri - dx * dx - dy * dy;
        if (h2 > 0.0) {
          auto& z = bottom[static_cast<std::size_t>(a * ny + b)];
          z = std::min(z, xm[i].z() - std::sqrt(h2));
        }
      }
  }
  double v = 0.0;
  for (double z : bottom) v += std::max(0.0, z - t) * cell * cell;
  return v;
}

}  // namespace

Packing generate_coated(const PackingSettings& s, const Packing& matrix) {
  const auto& c = s.coating;
  const auto& num = s.compaction;
  const Vec3 size = matrix.box_hi - matrix.box_lo;
  const double rc = 0.5 * c.primary_diameter;
  const double area = size[0] * size[1];
  // The matrix as it sits on the slab: lifted by the thickness
  const Vec3 lift(0.0, 0.0, c.thickness);
  std::vector<Vec3> xm = matrix.position;
  for (auto& q : xm) q += lift - matrix.box_lo;
  double d_max = 0.0;
  for (double rm : matrix.radius) d_max = std::max(d_max, 2.0 * rm);
  // Coating volume: the slab, plus (conform) the relief of the matrix's cut bottom face
  const double v_relief = c.conform ? relief_volume(xm, matrix.radius, size, c.thickness, d_max, rc) : 0.0;
  const double v_coating = area * c.thickness + v_relief;
  // Number of primaries from the target porosity: N V_p = (1 - porosity) V
  const auto n_coat = static_cast<std::size_t>(std::llround((1.0 - c.porosity) * v_coating / sphere_volume(rc)));
  if (n_coat < 1) fail("packing", "coating", "no primary fits the slab", "a thicker slab or finer primaries");

  // Random loose placement in a taller layer, then compressed down to the thickness: by a
  // flat top wall, or (conform) by the matrix itself, lowered as a rigid rough piston whose
  // cut grains the coating flows around (only the grains reaching below t + d_max + one
  // coating diameter take part: the rest cannot touch the coating)
  double height = std::max(c.thickness, (1.0 - c.porosity) * v_coating / area / kLooseFraction);
  std::vector<Vec3> x(n_coat);
  {
    Rng rng(derive_seed(s.seed, kStreamCoating));
    for (auto& q : x)
      q = Vec3(rng.uniform(rc, size[0] - rc), rng.uniform(rc, size[1] - rc), rng.uniform(rc, height - rc));
  }
  std::vector<std::size_t> obstacle;  // matrix grains acting as the piston's face
  if (c.conform)
    for (std::size_t i = 0; i < xm.size(); ++i)
      if (xm[i].z() - matrix.radius[i] < c.thickness + d_max + 2.0 * rc) obstacle.push_back(i);
  std::vector<Vec3> all = x;
  std::vector<double> radii(n_coat, rc);
  for (std::size_t i : obstacle) {
    all.push_back(xm[i] + Vec3(0.0, 0.0, height - c.thickness));
    radii.push_back(matrix.radius[i]);
  }
  std::vector<std::uint8_t> fixed(all.size(), 0);
  std::fill(fixed.begin() + static_cast<std::ptrdiff_t>(n_coat), fixed.end(), 1);
  Relaxer relaxer(&all, &radii);
  relaxer.set_fixed(std::move(fixed));
  // The box's top: the flat wall at the layer's height, or (conform) the deepest relief
  // above the piston's plane (the coating fills the valleys of the cut face, it does not
  // wander into the matrix's pores above them, where the piston has no grains)
  const double relief_top = d_max + rc;
  auto walls_at = [&](double h) {
    return Container{.kind = Container::kBox, .lo = Vec3::Zero(),
                     .hi = Vec3(size[0], size[1], c.conform ? h + relief_top : h)};
  };
  relaxer.relax(walls_at(height), 4 * num.max_sweeps, num.overlap_tolerance);
  while (height > c.thickness) {
    const double h_new = std::max(c.thickness, height * (1.0 - num.max_strain_step));
    for (std::size_t k = 0; k < n_coat; ++k) all[k][2] *= h_new / height;
    for (std::size_t k = n_coat; k < all.size(); ++k) all[k][2] -= height - h_new;
    height = h_new;
    relaxer.relax(walls_at(height), num.max_sweeps, kLooseToleranceFactor * num.overlap_tolerance);
  }
  const double overlap = relaxer.relax(walls_at(height), kFinalSweepFactor * num.max_sweeps, num.overlap_tolerance);
  x.assign(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(n_coat));
  const double z_top = c.conform ? c.thickness + relief_top : c.thickness;
  for (auto& q : x) {
    q[0] = std::clamp(q[0], rc, size[0] - rc);
    q[1] = std::clamp(q[1], rc, size[1] - rc);
    q[2] = std::clamp(q[2], rc, z_top - rc);
  }

  // Coating bonds among the coating grains (the interface bonds follow the assembly)
  Packing slab;
  slab.position = x;
  slab.radius.assign(n_coat, rc);
  slab.material.assign(n_coat, kCoating);
  slab.aggregate.assign(n_coat, -1);
  slab.box_hi = size + lift;
  detect_bonds(slab, s.bond_gap, s.weibull_shape, derive_seed(s.seed, kStreamCoatingBonds));
  sort_spatially(slab);  // continues the matrix's layers downwards

  // Assembly: matrix lifted by the thickness (same indices and bonds), coating appended
  Packing p = matrix;
  p.position = xm;
  p.box_lo = Vec3::Zero();
  p.box_hi = size + lift;
  const auto offset = static_cast<std::int32_t>(p.size());
  p.position.insert(p.position.end(), slab.position.begin(), slab.position.end());
  p.radius.insert(p.radius.end(), slab.radius.begin(), slab.radius.end());
  p.material.insert(p.material.end(), slab.material.begin(), slab.material.end());
  p.aggregate.insert(p.aggregate.end(), slab.aggregate.begin(), slab.aggregate.end());
  for (auto b : slab.bonds) {
    b.i += offset;
    b.j += offset;
    p.bonds.push_back(b);
  }
  // Interface bonds: matrix grain i and coating grain j within the bond gap, if asked for
  std::size_t n_interface = 0;
  if (c.bond_interface) {
    const double norm = 1.0 / std::tgamma(1.0 + 1.0 / s.weibull_shape);
    Rng rng(derive_seed(s.seed, kStreamInterfaceBonds));
    detail::for_each_near_pair(p.position, p.radius, s.bond_gap, [&](std::size_t i, std::size_t j) {
      if ((p.material[i] == kCoating) == (p.material[j] == kCoating)) return;
      p.bonds.push_back(PackingBond{.i = static_cast<std::int32_t>(std::min(i, j)),
                                    .j = static_cast<std::int32_t>(std::max(i, j)),
                                    .strength_factor = rng.weibull(s.weibull_shape) * norm});
      ++n_interface;
    });
  }  // appended after the matrix and slab bonds, which keep their order
  std::ostringstream d;
  d << "coated: " << matrix.description << "; on a coating slab of " << n_coat << " primaries, "
    << c.thickness << " m thick at the bottom (z = 0)";
  if (c.conform) d << ", pressed into the relief of the matrix's bottom face (" << v_relief << " m3 filled)";
  d << ", largest overlap " << overlap << " x radius, " << n_interface << " interface bonds";
  p.description = d.str();
  return p;
}

void detect_bonds(Packing& p, double bond_gap, double weibull_shape, std::uint64_t seed) {
  p.bonds.clear();
  const double norm = 1.0 / std::tgamma(1.0 + 1.0 / weibull_shape);  // 1 / mean of Weibull(k, 1)
  Rng rng(seed);
  detail::for_each_near_pair(p.position, p.radius, bond_gap, [&](std::size_t i, std::size_t j) {
    // Same aggregate, or both coating: never across aggregates or materials
    const bool same = p.material[i] == kCoating
                          ? p.material[j] == kCoating
                          : (p.aggregate[i] >= 0 && p.material[j] == kMatrix && p.aggregate[j] == p.aggregate[i]);
    if (!same) return;
    // Weibull factor X / Γ(1 + 1/k): mean 1, so bond σt has the nominal mean (Barbosa 2022b)
    p.bonds.push_back(PackingBond{.i = static_cast<std::int32_t>(i), .j = static_cast<std::int32_t>(j),
                                  .strength_factor = rng.weibull(weibull_shape) * norm});
  });
}

}  // namespace drilos::core
