// Geometry checks of a packing on input (issue 13): finite, inside the box, distinct centres,
// SI-metre scale, the section observable's memory bound; the 6-column text layout.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/core/observables.hpp"
#include "drilos/core/packing.hpp"
#include "drilos/core/packing_input.hpp"

namespace drilos::core {
namespace {

namespace fs = std::filesystem;

fs::path dir() {
  auto d = fs::temp_directory_path() / ("drilos_geometry_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// Three grains of 0.1 mm in a 0.5 mm box (the paper's scale)
Packing three() {
  Packing p;
  p.position = {Vec3(1e-4, 1e-4, 1e-4), Vec3(3e-4, 1e-4, 1e-4), Vec3(2e-4, 3e-4, 2e-4)};
  p.radius = {1e-4, 1e-4, 0.5e-4};
  p.material = {kMatrix, kMatrix, kCoating};
  p.aggregate = {0, 0, -1};
  p.aggregate_class = {0};
  p.box_lo = Vec3::Zero();
  p.box_hi = Vec3(5e-4, 5e-4, 5e-4);
  return p;
}

std::string message_of(auto&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PackingGeometry, PaperScalePackingPassesWithoutWarning) {
  EXPECT_TRUE(check_packing_geometry(three(), "p.h5").empty());
}

TEST(PackingGeometry, CentreOutsideTheBoxIsNamed) {
  Packing p = three();
  p.position[1] = Vec3(3e-4, 6e-4, 1e-4);  // y beyond box_hi = 5e-4
  const std::string m = message_of([&] { check_packing_geometry(p, "p.h5"); });
  EXPECT_NE(m.find("p.h5: sphere 2 of 3"), std::string::npos) << m;
  EXPECT_NE(m.find("outside the box"), std::string::npos) << m;
}

TEST(PackingGeometry, CoordinateOf1e300IsOutsideTheBox) {
  Packing p = three();
  p.position[0].x() = 1e300;
  const std::string m = message_of([&] { check_packing_geometry(p, "p.h5"); });
  EXPECT_NE(m.find("sphere 1 of 3"), std::string::npos) << m;
}

TEST(PackingGeometry, SphereListedTwiceIsNamed) {
  Packing p = three();
  p.position.push_back(p.position[2]);
  p.radius.push_back(p.radius[2]);
  p.material.push_back(kCoating);
  p.aggregate.push_back(-1);
  const std::string m = message_of([&] { check_packing_geometry(p, "p.txt"); });
  EXPECT_NE(m.find("spheres 3 and 4"), std::string::npos) << m;
  EXPECT_NE(m.find("the same centre"), std::string::npos) << m;
}

TEST(PackingGeometry, SphereWiderThanTheBoxIsNamed) {
  Packing p = three();
  p.radius[2] = 3e-4;  // diameter 0.6 mm in a 0.5 mm box
  const std::string m = message_of([&] { check_packing_geometry(p, "p.h5"); });
  EXPECT_NE(m.find("wider than the box"), std::string::npos) << m;
}

// Radii 0.55–0.66 m in a 10 m box: a packing written in millimetres. The warning states the
// scale found and the entry pressures 2γ/r it implies (2 × 0.0728 / 0.66 = 0.2206 Pa).
TEST(PackingGeometry, MillimetreLikeRadiiAreWarnedWithTheirScale) {
  Packing p = three();
  for (auto& x : p.position) x *= 2e4;  // 2–6 m
  p.radius = {0.55, 0.66, 0.6};
  p.box_hi = Vec3(10, 10, 10);
  const auto w = check_packing_geometry(p, "mm.txt");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("mm.txt: particle radii 0.55 – 0.66 m"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("SI metres"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("0.2206"), std::string::npos) << w[0];
}

// An HDF5 packing whose positions were overwritten mid-file (-1.9e230): named on loading,
// not inside the DEM.
TEST(PackingGeometry, CorruptedHdf5PositionsAreNamedOnLoad) {
  const auto path = dir() / "corrupt.h5";
  write_packing_h5(path, three());
  {
    auto f = h5::File::open_rw(path);
    std::vector<double> pos(9, -1.9e230);
    f.write<double>("particles/position", pos.data(), {3, 3}, "m");
  }
  const std::string m = message_of([&] { (void)load_packing(path); });
  EXPECT_NE(m.find(path.string() + ": sphere 1 of 3"), std::string::npos) << m;
  EXPECT_NE(m.find("outside the box"), std::string::npos) << m;
}

// --help documents "x y z r [material [aggregate]]": six columns are read
TEST(PackingGeometry, SixColumnTextPackingKeepsAggregateIds) {
  const auto path = dir() / "six.txt";
  std::ofstream(path) << "1e-4 1e-4 1e-4 1e-4 0 2\n3e-4 1e-4 1e-4 1e-4 0 2\n2e-4 3e-4 2e-4 0.5e-4 1 -1\n";
  const Packing p = load_packing(path);
  EXPECT_EQ(p.aggregate, (std::vector<std::int32_t>{2, 2, -1}));
  EXPECT_EQ(p.material, (std::vector<std::int32_t>{kMatrix, kMatrix, kCoating}));
  EXPECT_EQ(p.aggregate_class.size(), 3u);  // ids 0..2
  std::ofstream(path) << "1e-4 1e-4 1e-4 1e-4 0 -2\n";
  const std::string m = message_of([&] { (void)load_packing(path); });
  EXPECT_NE(m.find("line 1"), std::string::npos) << m;
  EXPECT_NE(m.find("aggregate"), std::string::npos) << m;
}

// A 10 m × 10 m section at 3 µm is 1.1e13 pixels (11 TB of mask): a named error with the
// pixel that fits (√(100 m² / 2^28) = 6.1e-4 m), instead of std::bad_alloc.
TEST(SectionResolution, MaskBeyondTheMemoryBoundIsANamedError) {
  const std::string m = message_of([] { check_section_resolution(Vec3::Zero(), Vec3(10, 10, 10), 0.55, 3e-6, "mm.txt"); });
  EXPECT_NE(m.find("mm.txt: section observable"), std::string::npos) << m;
  EXPECT_NE(m.find("1.11e+13 pixels"), std::string::npos) << m;
  EXPECT_NE(m.find("section_pixel ≥ 0.00061"), std::string::npos) << m;
  // The paper's sample: 1.5 mm at 3 µm = 250 000 pixels, grains of 50 µm: fine
  EXPECT_EQ(check_section_resolution(Vec3::Zero(), Vec3(1.5e-3, 1.5e-3, 1.5e-3), 5e-5, 3e-6, "p.h5"), "");
  // A pixel of 30 µm on grains of 50 µm radius: fewer than 2 pixels per radius
  EXPECT_NE(check_section_resolution(Vec3::Zero(), Vec3(1.5e-3, 1.5e-3, 1.5e-3), 5e-5, 3e-5, "p.h5").find("half the smallest radius"),
            std::string::npos);
}

}  // namespace
}  // namespace drilos::core
