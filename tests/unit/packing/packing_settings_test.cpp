// [packing] settings: strict reading, presets, provenance round trip.
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "drilos/base/error.hpp"
#include "drilos/base/toml_config.hpp"
#include "drilos/core/packing.hpp"

namespace drilos::core {
namespace {

std::string message_of(auto&& f) {
  try {
    f();
  } catch (const drilos::Error& e) {
    return e.what();
  }
  return "(no error)";
}

PackingSettings parse(const std::string& text) {
  auto doc = ConfigFile::parse(text, "my.toml");
  PackingSettings s = read_packing_settings(doc.table("packing"));
  doc.finish();
  return s;
}

TEST(PackingSettings, MissingKeysKeepThePaperDefaults) {
  const PackingSettings s = parse("[packing]\nseed = 3\n");
  EXPECT_EQ(s.seed, 3u);
  EXPECT_EQ(s.coarse.n_primaries, 3600);
  EXPECT_EQ(s.fine.n_sites, 3590);
  EXPECT_DOUBLE_EQ(s.porosity, 0.42);
  EXPECT_DOUBLE_EQ(s.coating.porosity, 0.33);
  EXPECT_DOUBLE_EQ(s.weibull_shape, 1.5);
}

TEST(PackingSettings, UnknownKeyNamesFileAndKey) {
  const std::string msg = message_of([] { parse("[packing]\nporosty = 0.4\n"); });
  EXPECT_NE(msg.find("my.toml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("packing.porosty"), std::string::npos) << msg;
  const std::string sub = message_of([] { parse("[packing.coarse]\nn_primary = 4\n"); });
  EXPECT_NE(sub.find("packing.coarse.n_primary"), std::string::npos) << sub;
}

TEST(PackingSettings, PackingStageChecksOnlyItsOwnSection) {
  // Other stages' sections are theirs to check; an unknown [packing] key is still an error
  auto doc = ConfigFile::parse("[dem]\nanything = 1\n[packing]\nseed = 2\n", "multi.toml");
  read_packing_settings(doc.table("packing"));
  EXPECT_NO_THROW(doc.finish_section("packing"));
  EXPECT_THROW(doc.finish(), drilos::Error);
  auto bad = ConfigFile::parse("[dem]\nanything = 1\n[packing]\nsed = 2\n", "multi.toml");
  read_packing_settings(bad.table("packing"));
  const std::string msg = message_of([&] { bad.finish_section("packing"); });
  EXPECT_NE(msg.find("packing.sed"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("dem.anything"), std::string::npos) << msg;
}

TEST(PackingSettings, MistypedValueNamesFileKeyAndExpectedType) {
  std::string msg = message_of([] { parse("[packing]\nporosity = \"high\"\n"); });
  EXPECT_NE(msg.find("my.toml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("packing.porosity"), std::string::npos) << msg;
  EXPECT_NE(msg.find("a number"), std::string::npos) << msg;
  msg = message_of([] { parse("[packing.fine]\nn_sites = 2.5\n"); });
  EXPECT_NE(msg.find("packing.fine.n_sites"), std::string::npos) << msg;
  EXPECT_NE(msg.find("an integer"), std::string::npos) << msg;
}

TEST(PackingSettings, OutOfRangeValuesAreErrors) {
  EXPECT_NE(message_of([] { parse("[packing]\nporosity = 1.2\n"); }).find("packing.porosity"), std::string::npos);
  EXPECT_NE(message_of([] { parse("[packing.coarse]\nprimary_diameter = -1e-5\n"); }).find("packing.coarse.primary_diameter"),
            std::string::npos);
  // 5000 primaries of 0.1 mm do not fit a 1 mm shell
  EXPECT_NE(message_of([] { parse("[packing.coarse]\nprimary_diameter = 1e-4\nn_primaries = 5000\n"); }).find("packing.coarse.n_primaries"),
            std::string::npos);
  // The limit itself, 0.6 = 75 x 0.2³, is accepted despite its round-off (75 x 0.008 > 0.6
  // in binary); one primary more is refused
  EXPECT_EQ(message_of([] { parse("[packing.coarse]\nprimary_diameter = 0.2e-3\nn_primaries = 75\n"); }), "(no error)");
  EXPECT_NE(message_of([] { parse("[packing.coarse]\nprimary_diameter = 0.2e-3\nn_primaries = 76\n"); }).find("packing.coarse.n_primaries"),
            std::string::npos);
  EXPECT_NE(message_of([] { parse("[packing.coating]\nporosity = 0.1\n"); }).find("packing.coating.porosity"), std::string::npos);
}

TEST(PackingSettings, TomlOfTheSettingsReadsBackToTheSameSettings) {
  PackingSettings s;
  s.seed = 42;
  s.porosity = 0.45;
  s.fine.n_sites = 17;
  s.coating.thickness = 1.25e-4;
  s.compaction.max_sweeps = 77;
  const PackingSettings t = parse(packing_settings_toml(s));
  EXPECT_EQ(packing_settings_toml(t), packing_settings_toml(s));
  EXPECT_EQ(t.fine.n_sites, 17);
  EXPECT_EQ(t.coating.thickness, 1.25e-4);
}

TEST(Presets, ShippedPresetsReadStrictlyAndResolveByName) {
  setenv("DRILOS_DATA_DIR", (std::filesystem::path(DRILOS_SOURCE_DIR) / "data").c_str(), 1);
  for (const char* name : {"ci", "demo", "paper", "paper-diameters"}) {
    const auto path = resolve_preset(name);
    EXPECT_EQ(path.filename(), std::string(name) + ".toml");
    auto doc = ConfigFile::load(path);
    const PackingSettings s = read_packing_settings(doc.table("packing"));
    EXPECT_NO_THROW(doc.finish_section("packing")) << name;
    EXPECT_GT(s.coarse.n_sites, 0) << name;
    EXPECT_GT(s.fine.n_sites, s.coarse.n_sites) << name;
  }
  EXPECT_EQ(resolve_preset((std::filesystem::path(DRILOS_SOURCE_DIR) / "data/presets/ci.toml").string()).filename(), "ci.toml");
  const std::string msg = message_of([] { resolve_preset("no_such_preset"); });
  EXPECT_NE(msg.find("no_such_preset"), std::string::npos) << msg;
  EXPECT_NE(message_of([] { resolve_preset("/nowhere/x.toml"); }).find("/nowhere/x.toml"), std::string::npos);
}

}  // namespace
}  // namespace drilos::core
