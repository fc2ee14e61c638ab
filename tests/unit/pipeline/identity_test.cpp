// Stage identities: the settings and inputs behind an output, compared key by key.
#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>

#include "drilos/core/packing.hpp"
#include "drilos/pipeline/identity.hpp"
#include "drilos/base/error.hpp"
#include "drilos/pipeline/stages.hpp"
#include "drilos/pipeline/sweep.hpp"

namespace drilos::pipeline {
namespace {

TEST(Identity, TomlKeysAreFlattenedUnderTheirTables) {
  Identity id;
  id.add_toml("# comment\n[train]\nn_trees = 50  # trees\nseed = 2\n\n[packing.coarse]\ndiameter = 1e-3\n", "");
  const auto& e = id.entries();
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e.at("train.n_trees"), "50");
  EXPECT_EQ(e.at("packing.coarse.diameter"), "1e-3");
}

TEST(Identity, DifferencesNameEachChangedAddedAndRemovedKey) {
  Identity before, after;
  before.add_toml("[train]\nn_trees = 50\nseed = 2\n");
  before.add("input.sweep", "aaaa");
  after.add_toml("[train]\nn_trees = 10\nseed = 2\nmax_depth = 5\n");
  EXPECT_EQ(after.differences(before),
            "train.max_depth: (not recorded) → 5; train.n_trees: 50 → 10; input.sweep: aaaa → (no longer set)");
  EXPECT_EQ(before.differences(before), "");
}

TEST(Identity, SavedTextReadsBackEqual) {
  const auto path = std::filesystem::temp_directory_path() / ("drilos_identity_" + std::to_string(::getpid()) + ".toml");
  Identity id;
  id.add_toml(train_settings_toml(TrainSettings{}));
  id.add("input.sweep", "0123456789abcdef");
  id.save(path);
  const auto back = Identity::load(path);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(id.differences(*back), "");
  EXPECT_EQ(back->hash(), id.hash());
  std::filesystem::remove(path);
  EXPECT_FALSE(Identity::load(path).has_value());
}

// A changed packing seed is seen by the pack stage's identity (the probe of issue 13: seed 7
// in a folder made with seed 1 used to print "done already, skipped")
TEST(Identity, PackingSeedChangeIsNamed) {
  core::PackingSettings a, b;
  a.seed = 1;
  b.seed = 7;
  Identity ia, ib;
  ia.add_toml(core::packing_settings_toml(a));
  ib.add_toml(core::packing_settings_toml(b));
  EXPECT_EQ(ib.differences(ia).find("packing.seed: 1 → 7"), 0u) << ib.differences(ia);
}

}  // namespace
}  // namespace drilos::pipeline

namespace drilos::pipeline {
namespace {

// Micro parameters by material and quantity: names round-trip, settings_for_draw and the
// calibration write the field the name says, whatever their position
TEST(MicroParameter, NamesRoundTripAndSelectTheirSetting) {
  for (const std::int32_t m : {core::kMatrix, core::kCoating})
    for (const MicroQuantity q : {MicroQuantity::young, MicroQuantity::bond_strength}) {
      const MicroParameter p{m, q};
      const auto back = MicroParameter::parse(p.name(), "test");
      EXPECT_EQ(back.material, m);
      EXPECT_EQ(back.quantity, q);
    }
  EXPECT_EQ((MicroParameter{core::kCoating, MicroQuantity::bond_strength}).name(), "coating_bond_strength_Pa");
  EXPECT_THROW(MicroParameter::parse("x1", "forest.h5"), Error);
  core::SimulationSettings s;
  const auto drawn = settings_for_draw(s, core::kCoating, {7e6, 3e5});
  EXPECT_EQ(drawn.materials[core::kCoating].young_Pa, 7e6);
  EXPECT_EQ(drawn.materials[core::kCoating].bond_strength_Pa, 3e5);
  EXPECT_EQ(drawn.materials[core::kMatrix].young_Pa, s.materials[core::kMatrix].young_Pa);
  // A calibration listing bond strength first still sets each field by name
  CalibrationOutcome cal;
  cal.parameters = {{"matrix_bond_strength_Pa", {600, 0, 0}, 600, 0}, {"matrix_young_Pa", {8e6, 0, 0}, 8e6, 0}};
  apply_calibration(s, core::kMatrix, cal);
  EXPECT_EQ(s.materials[core::kMatrix].young_Pa, 8e6);
  EXPECT_EQ(s.materials[core::kMatrix].bond_strength_Pa, 600);
}

}  // namespace
}  // namespace drilos::pipeline
