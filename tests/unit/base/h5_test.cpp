#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"

namespace fs = std::filesystem;
using namespace drilos;

static fs::path tmpdir() {
  auto d = fs::temp_directory_path() / ("drilos_base_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

TEST(H5, RoundTripDatasetsAndAttributes) {
  const auto path = tmpdir() / "rt.h5";
  {
    auto f = h5::File::create(path);
    std::vector<double> r{1e-5, 2e-5, 3e-5, 4e-5, 5e-5, 6e-5};
    f.write("particles/radius", r.data(), {3, 2}, "m");
    f.write("particles/material", std::vector<std::int32_t>{0, 1, 1});
    f.write_strings("names", {"x1", "bond_strength"});
    f.set_attr("/", "seed", std::int64_t{42});
    f.set_attr("/", "preset", "ci");
    f.set_attr("particles/radius", "scale", 0.5);
  }
  auto f = h5::File::open(path);
  h5::Shape s;
  auto r = f.read<double>("particles/radius", &s);
  ASSERT_EQ(s, (h5::Shape{3, 2}));
  EXPECT_DOUBLE_EQ(r[5], 6e-5);
  EXPECT_EQ(f.attr_string("particles/radius", "unit"), "m");
  EXPECT_EQ(f.attr_int("/", "seed"), 42);
  EXPECT_EQ(f.attr_string("/", "preset"), "ci");
  EXPECT_DOUBLE_EQ(f.attr_double("particles/radius", "scale"), 0.5);
  EXPECT_EQ(f.read<std::int32_t>("particles/material")[2], 1);
  EXPECT_EQ(f.read_strings("names")[1], "bond_strength");
  EXPECT_TRUE(f.exists("particles/material"));
  EXPECT_FALSE(f.exists("bonds/strength"));
}

TEST(H5, MissingDatasetNamesFileAndDataset) {
  const auto path = tmpdir() / "missing.h5";
  { auto f = h5::File::create(path); f.write("a", std::vector<double>{1.0}); }
  auto f = h5::File::open(path);
  try {
    f.read<double>("bonds/strength");
    FAIL() << "no throw";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path.string()), std::string::npos) << m;
    EXPECT_NE(m.find("bonds/strength"), std::string::npos) << m;
  }
  EXPECT_THROW(h5::File::open(tmpdir() / "nope.h5"), Error);
}

TEST(AtomicFile, UncommittedOutputLeavesNothing) {
  const auto path = tmpdir() / "out.txt";
  fs::remove(path);
  {
    AtomicFile out(path);
    std::ofstream(out.temp_path()) << "half";
    EXPECT_TRUE(fs::exists(out.temp_path()));
  }
  EXPECT_FALSE(fs::exists(path));
  write_text_atomic(path, "whole");
  EXPECT_TRUE(fs::exists(path));
}
