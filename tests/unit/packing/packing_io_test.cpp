// Packing files: HDF5 and text round trips, and bad input naming the file and the place.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/core/packing.hpp"

namespace drilos::core {
namespace {

namespace fs = std::filesystem;

class PackingFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("drilos_pack_io_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
};

// Three spheres: two of one aggregate (bonded), one of the coating
Packing hand_built() {
  Packing p;
  p.position = {Vec3(1e-4, 2e-4, 3e-4), Vec3(2.9e-4, 2e-4, 3e-4), Vec3(0.3e-4, 0.3e-4, 0.2e-4)};
  p.radius = {1e-4, 0.9e-4, 0.2e-4};
  p.material = {kMatrix, kMatrix, kCoating};
  p.aggregate = {0, 0, -1};
  p.aggregate_class = {1};
  p.bonds = {PackingBond{.i = 0, .j = 1, .strength_factor = 0.734}};
  p.box_lo = Vec3::Zero();
  p.box_hi = Vec3(4e-4, 4e-4, 5e-4);
  p.preset = "hand";
  p.seed = 17;
  p.description = "three spheres";
  return p;
}

void write(const fs::path& f, const std::string& text) { std::ofstream(f) << text; }

std::string message_of(auto&& f) {
  try {
    f();
  } catch (const drilos::Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST_F(PackingFiles, Hdf5RoundTripIsExact) {
  const Packing p = hand_built();
  write_packing_h5(dir / "p.h5", p, "[packing]\nseed = 17\n");
  const Packing q = read_packing_h5(dir / "p.h5");
  EXPECT_EQ(q.position, p.position);
  EXPECT_EQ(q.radius, p.radius);
  EXPECT_EQ(q.material, p.material);
  EXPECT_EQ(q.aggregate, p.aggregate);
  EXPECT_EQ(q.aggregate_class, p.aggregate_class);
  ASSERT_EQ(q.bonds.size(), 1u);
  EXPECT_EQ(q.bonds[0].i, 0);
  EXPECT_EQ(q.bonds[0].j, 1);
  EXPECT_EQ(q.bonds[0].strength_factor, 0.734);
  EXPECT_EQ(q.box_lo, p.box_lo);
  EXPECT_EQ(q.box_hi, p.box_hi);
  EXPECT_EQ(q.preset, "hand");
  EXPECT_EQ(q.seed, 17u);
  EXPECT_EQ(q.description, "three spheres");
  // Units and provenance as attributes
  const auto f = h5::File::open(dir / "p.h5");
  EXPECT_EQ(f.attr_string("particles/position", "unit"), "m");
  EXPECT_EQ(f.attr_string("particles/radius", "unit"), "m");
  EXPECT_EQ(f.attr_string("/", "settings"), "[packing]\nseed = 17\n");
  EXPECT_FALSE(f.attr_string("/", "program_version").empty());
}

TEST_F(PackingFiles, Hdf5MissingDatasetNamesFileAndDataset) {
  {
    auto f = h5::File::create(dir / "bad.h5");
    f.set_attr("/", "format", "drilos-packing");
    f.write<double>("particles/position", std::vector<double>{0, 0, 0}.data(), {1, 3}, "m");
    f.write("particles/radius", std::vector<double>{1.0}, "m");
  }
  const std::string msg = message_of([&] { read_packing_h5(dir / "bad.h5"); });
  EXPECT_NE(msg.find((dir / "bad.h5").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("particles/material"), std::string::npos) << msg;
  const std::string none = message_of([&] { read_packing_h5(dir / "none.h5"); });
  EXPECT_NE(none.find("none.h5"), std::string::npos) << none;
}

TEST_F(PackingFiles, Hdf5NegativeRadiusNamesDatasetAndRow) {
  Packing p = hand_built();
  p.radius[2] = -1e-5;
  write_packing_h5(dir / "neg.h5", p);
  const std::string msg = message_of([&] { read_packing_h5(dir / "neg.h5"); });
  EXPECT_NE(msg.find("particles/radius"), std::string::npos) << msg;
  EXPECT_NE(msg.find("row 2"), std::string::npos) << msg;
}

TEST_F(PackingFiles, FailedWriteLeavesNoFile) {
  Packing p = hand_built();
  p.material.pop_back();  // inconsistent arrays
  EXPECT_THROW(write_packing_h5(dir / "x.h5", p), drilos::Error);
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST_F(PackingFiles, TextRoundTripKeepsPositionsRadiiMaterialsAndBox) {
  const Packing p = hand_built();
  write_packing_text(dir / "p.txt", p);
  const Packing q = read_packing_text(dir / "p.txt");
  EXPECT_EQ(q.position, p.position);  // shortest round-trip decimal: exact
  EXPECT_EQ(q.radius, p.radius);
  EXPECT_EQ(q.material, p.material);
  EXPECT_EQ(q.box_lo, p.box_lo);
  EXPECT_EQ(q.box_hi, p.box_hi);
  EXPECT_EQ(q.aggregate, std::vector<std::int32_t>(3, -1));
}

TEST_F(PackingFiles, TextWithoutBoxUsesTheBoundingBoxOfTheSpheres) {
  write(dir / "p.csv", "# x, y, z, r\n0, 0, 0, 1\n3, 1, 0.5, 0.5\n\n");
  const Packing q = read_packing_text(dir / "p.csv");
  EXPECT_EQ(q.box_lo, Vec3(-1, -1, -1));
  EXPECT_EQ(q.box_hi, Vec3(3.5, 1.5, 1));
  EXPECT_EQ(q.material, std::vector<std::int32_t>(2, kMatrix));
  const Packing r = read_packing_text(dir / "p.csv", std::pair{Vec3(-2, -2, -2), Vec3(5, 5, 5)});
  EXPECT_EQ(r.box_hi, Vec3(5, 5, 5));
}

TEST_F(PackingFiles, TextMalformedLineNamesFileAndLine) {
  write(dir / "bad.txt", "# header\n0 0 0 1e-4 0\n1e-4 2e-4 x3 1e-4\n");
  std::string msg = message_of([&] { read_packing_text(dir / "bad.txt"); });
  EXPECT_NE(msg.find((dir / "bad.txt").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
  write(dir / "short.txt", "0 0 0 1e-4\n0 0\n");
  msg = message_of([&] { read_packing_text(dir / "short.txt"); });
  EXPECT_NE(msg.find("line 2"), std::string::npos) << msg;
  write(dir / "mat.txt", "0 0 0 1e-4 7\n");
  msg = message_of([&] { read_packing_text(dir / "mat.txt"); });
  EXPECT_NE(msg.find("line 1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("material"), std::string::npos) << msg;
}

TEST_F(PackingFiles, TextNegativeRadiusNamesFileAndLine) {
  write(dir / "neg.txt", "0 0 0 1e-4\n1 1 1 -2e-4 1\n");
  const std::string msg = message_of([&] { read_packing_text(dir / "neg.txt"); });
  EXPECT_NE(msg.find("neg.txt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("radius"), std::string::npos) << msg;
}

}  // namespace
}  // namespace drilos::core
