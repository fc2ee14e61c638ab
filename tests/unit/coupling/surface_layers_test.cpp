// Whole-surface height and the layers of a coated sample (observables_surface.cpp), on
// hand-built surfaces and blocks whose answers are worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "drilos/core/observables.hpp"

using namespace drilos::core;

namespace {

// A square layer of equal spheres of radius r on a regular a × a lattice at height z(x, y).
struct Layer {
  std::vector<Vec3> position;
  std::vector<double> radius;
  std::vector<std::uint8_t> mask;
  void add(const Vec3& c, double r, bool counted = true) {
    position.push_back(c);
    radius.push_back(r);
    mask.push_back(counted ? 1 : 0);
  }
};

// Mean over the rays of a grid of the cap height of one sphere per lattice cell, computed
// independently by brute force over all spheres for each ray.
double brute_mean(const Layer& l, const Vec3& lo, const Vec3& hi, int n, double fraction) {
  double sum = 0.0;
  for (int iy = 0; iy < n; ++iy)
    for (int ix = 0; ix < n; ++ix) {
      const double x = lo.x() + 0.5 * (1 - fraction) * (hi.x() - lo.x()) + (ix + 0.5) * fraction * (hi.x() - lo.x()) / n;
      const double y = lo.y() + 0.5 * (1 - fraction) * (hi.y() - lo.y()) + (iy + 0.5) * fraction * (hi.y() - lo.y()) / n;
      double h = lo.z();
      for (std::size_t k = 0; k < l.radius.size(); ++k) {
        if (!l.mask[k]) continue;
        const double q = l.radius[k] * l.radius[k] - std::pow(x - l.position[k].x(), 2) - std::pow(y - l.position[k].y(), 2);
        if (q >= 0.0) h = std::max(h, l.position[k].z() + std::sqrt(q));
      }
      sum += h;
    }
  return sum / (n * n);
}

}  // namespace

TEST(SurfaceGrid, FlatLayerOfTouchingSpheresReadsTheMeanCapHeight) {
  // Spheres r = 1 touching on a square lattice of spacing 2, centres at z = 1: a ray at
  // horizontal distance d < 1 from a centre reads 1 + √(1 − d²); rays between four spheres see
  // the floor (0). Over one lattice cell (area 4) the mean is therefore
  // (disc area π × 1 + hemisphere volume 2π/3) / 4.
  Layer l;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) l.add(Vec3(1.0 + 2.0 * i, 1.0 + 2.0 * j, 1.0), 1.0);
  const Vec3 lo(0, 0, 0), hi(20, 20, 2);
  SurfaceGrid g;
  SurfaceGridSettings s;
  s.n = 400;
  s.fraction = 0.8;  // 16 × 16 = 8 × 8 whole cells: the grid covers whole lattice cells
  surface_grid(l.position, l.radius, l.mask, lo, hi, s, g);
  const double exact = (M_PI * 1.0 + 2.0 * M_PI / 3.0) / 4.0;  // floor 0 where uncovered
  EXPECT_NEAR(g.mean_height, exact, 0.01 * exact);  // midpoint rays: O(h^1.5) at the disc edges
  EXPECT_NEAR(g.mean_height, brute_mean(l, lo, hi, 400, 0.8), 1e-12);
  EXPECT_LT(g.n_hits, 400 * 400);  // the gaps between spheres read the floor
}

TEST(SurfaceGrid, TiltedLayerReadsItsMeanHeightAndAgreesWithBruteForce) {
  // Spheres on a plane z = 5 + 0.1 x: the mean over a centred grid is the plane's value at
  // the centre plus the (tilt-independent) mean cap profile of the flat case.
  Layer flat, tilted;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      const double x = 1.0 + 2.0 * i, y = 1.0 + 2.0 * j;
      flat.add(Vec3(x, y, 5.0), 1.0);
      tilted.add(Vec3(x, y, 5.0 + 0.1 * (x - 10.0)), 1.0);
    }
  const Vec3 lo(0, 0, 0), hi(20, 20, 10);
  SurfaceGridSettings s;
  s.n = 64;
  s.fraction = 0.8;
  SurfaceGrid gf, gt;
  surface_grid(flat.position, flat.radius, flat.mask, lo, hi, s, gf);
  surface_grid(tilted.position, tilted.radius, tilted.mask, lo, hi, s, gt);
  EXPECT_NEAR(gt.mean_height, brute_mean(tilted, lo, hi, 64, 0.8), 1e-12);
  // Symmetric tilt about the grid's centre: the means agree up to the grid's sampling of the caps
  EXPECT_NEAR(gt.mean_height, gf.mean_height, 2e-2);
}

TEST(SurfaceGrid, LooseGrainOutsideTheMaskDoesNotCount) {
  Layer l;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) l.add(Vec3(1.0 + 2.0 * i, 1.0 + 2.0 * j, 1.0), 1.0);
  const Vec3 lo(0, 0, 0), hi(12, 12, 10);
  SurfaceGridSettings s;
  s.n = 48;
  SurfaceGrid without, with_loose_masked, with_loose_counted;
  surface_grid(l.position, l.radius, l.mask, lo, hi, s, without);
  l.add(Vec3(6.0, 6.0, 6.0), 1.0, false);  // hovering above the surface, attached to nothing
  surface_grid(l.position, l.radius, l.mask, lo, hi, s, with_loose_masked);
  EXPECT_DOUBLE_EQ(with_loose_masked.mean_height, without.mean_height);
  l.mask.back() = 1;
  surface_grid(l.position, l.radius, l.mask, lo, hi, s, with_loose_counted);
  EXPECT_GT(with_loose_counted.mean_height, without.mean_height + 0.01);
  EXPECT_NEAR(with_loose_counted.mean_height, brute_mean(l, lo, hi, 48, 0.6), 1e-12);
}

TEST(SurfaceGrid, HoleInTheSurfaceReadsWhatLiesBelowIt) {
  // Two stacked layers; remove a 2 × 2 block of the top layer: the rays over the hole that
  // hit a sphere read the lower layer's caps (2 lower), the others see the floor in both
  // cases, so the mean drops by 2 × (hole's share of the grid 1/16) × (covered fraction π/4).
  Layer full, holed;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 2; ++k) {
        const Vec3 c(1.0 + 2.0 * i, 1.0 + 2.0 * j, 1.0 + 2.0 * k);
        full.add(c, 1.0);
        if (!(k == 1 && (i == 4 || i == 5) && (j == 4 || j == 5))) holed.add(c, 1.0);
      }
  const Vec3 lo(0, 0, 0), hi(20, 20, 10);
  SurfaceGridSettings s;
  s.n = 200;
  s.fraction = 0.8;  // 16 × 16 around the centre; the 4 × 4 hole is 1/16 of it
  SurfaceGrid gf, gh;
  surface_grid(full.position, full.radius, full.mask, lo, hi, s, gf);
  surface_grid(holed.position, holed.radius, holed.mask, lo, hi, s, gh);
  EXPECT_NEAR(gf.mean_height - gh.mean_height, 2.0 * (M_PI / 4.0) / 16.0, 2e-3);
  EXPECT_NEAR(gh.mean_height, brute_mean(holed, lo, hi, 200, 0.8), 1e-12);
}

TEST(LayerHeights, LayeredBlockCompressedByKnownFactorsGivesTheLayerStrains) {
  // Slab of coating grains (r 0.5) in 2 layers on the floor, then 1 interface layer and 3
  // layers of matrix grains (r 1) above; compress each layer by its own factor about its base
  // and check ln(h0/h) per layer.
  const double r_c = 0.5, r_m = 1.0;
  std::vector<Vec3> pos;
  std::vector<double> rad;
  std::vector<std::int32_t> mat;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      for (int k = 0; k < 2; ++k) {
        pos.emplace_back(0.5 + i, 0.5 + j, r_c + 2 * r_c * k);
        rad.push_back(r_c);
        mat.push_back(1);
      }
    }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 4; ++k) {
        pos.emplace_back(1.0 + 2 * i, 1.0 + 2 * j, 2.0 + r_m + 2 * r_m * k);
        rad.push_back(r_m);
        mat.push_back(0);
      }
  const double floor = 0.0, top0 = 2.0 + 8.0;  // slab 2 thick, matrix layers to 10
  const auto iface = interface_layer(pos, rad, mat, floor);
  // Interface grains: the lowest matrix layer only (its bottom at the slab top, < one diameter)
  int n_iface = 0;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    n_iface += iface[k];
    if (iface[k]) {
      EXPECT_DOUBLE_EQ(pos[k].z(), 3.0);
    }
  }
  EXPECT_EQ(n_iface, 9);
  const LayerHeights h0 = layer_heights(pos, mat, iface, floor, top0);
  EXPECT_DOUBLE_EQ(h0.slab, 2.0);       // 2 × mean centre height 1.0
  EXPECT_DOUBLE_EQ(h0.interface, 1.0);  // slab top 2 → interface centres 3
  EXPECT_DOUBLE_EQ(h0.matrix, 7.0);     // 3 → top 10
  // Compress: slab by 0.9 about the floor, interface gap by 0.8, matrix above by 0.95
  const double fs = 0.9, fi = 0.8, fm = 0.95;
  std::vector<Vec3> moved = pos;
  const double slab_top = fs * 2.0, z_i = slab_top + fi * 1.0;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    if (mat[k] == 1) moved[k].z() = fs * pos[k].z();
    else moved[k].z() = z_i + fm * (pos[k].z() - 3.0);
  }
  const LayerHeights h = layer_heights(moved, mat, iface, floor, z_i + fm * 7.0);
  EXPECT_NEAR(std::log(h0.slab / h.slab), -std::log(fs), 1e-12);
  EXPECT_NEAR(std::log(h0.interface / h.interface), -std::log(fi), 1e-12);
  EXPECT_NEAR(std::log(h0.matrix / h.matrix), -std::log(fm), 1e-12);
  // Without coating grains there are no layers
  std::vector<std::int32_t> all_matrix(mat.size(), 0);
  EXPECT_TRUE(interface_layer(pos, rad, all_matrix, floor).empty());
}
