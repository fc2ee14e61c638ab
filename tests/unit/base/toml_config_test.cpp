#include <gtest/gtest.h>

#include "drilos/base/error.hpp"
#include "drilos/base/toml_config.hpp"

using namespace drilos;

TEST(ConfigFile, ReadsValuesAndDefaults) {
  auto doc = ConfigFile::parse("[packing]\nporosity = 0.42\nn = 3\nsteps = [50, 100.5]\n", "t.toml");
  auto p = doc.table("packing");
  EXPECT_DOUBLE_EQ(p.get("porosity", 0.0), 0.42);
  EXPECT_EQ(p.require<int64_t>("n"), 3);
  EXPECT_DOUBLE_EQ(p.get<double>("n", 0.0), 3.0);  // integer accepted as number
  EXPECT_EQ(p.get<std::vector<double>>("steps", {}).size(), 2u);
  EXPECT_EQ(p.get<std::string>("absent", "x"), "x");
  EXPECT_NO_THROW(doc.finish());
}

TEST(ConfigFile, UnknownKeyIsAnErrorNamingFileAndKey) {
  auto doc = ConfigFile::parse("[packing]\nporosity = 0.42\nporosty = 0.4\n", "ci.toml");
  doc.table("packing").get("porosity", 0.0);
  try {
    doc.finish();
    FAIL();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("ci.toml"), std::string::npos) << m;
    EXPECT_NE(m.find("packing.porosty"), std::string::npos) << m;
  }
}

TEST(ConfigFile, WrongTypeAndSyntaxErrors) {
  auto doc = ConfigFile::parse("[dem]\nyoung = \"stiff\"\n", "d.toml");
  try {
    doc.table("dem").get("young", 1.0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("dem.young"), std::string::npos);
  }
  try {
    ConfigFile::parse("[dem\nx=1\n", "bad.toml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("line 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ConfigFile::parse("a=1\n", "r.toml").root().require<double>("b"), Error);
}
