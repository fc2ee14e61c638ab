// SimulationSettings: strict TOML reading, validation, TOML round trip.
#include <gtest/gtest.h>

#include <string>

#include "drilos/base/error.hpp"
#include "drilos/base/toml_config.hpp"
#include "drilos/core/drainage_run.hpp"

namespace {

using drilos::ConfigFile;
using drilos::core::SimulationSettings;

SimulationSettings parse(const std::string& text) {
  ConfigFile doc = ConfigFile::parse(text, "test.toml");
  SimulationSettings s;
  drilos::core::read_simulation_settings(doc, s);
  doc.finish();
  drilos::core::validate(s);
  return s;
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const drilos::Error& e) {
    return e.what();
  }
  return "";
}

TEST(SimulationSettings, DefaultsArePapersPressureSteps) {
  const SimulationSettings s = parse("");
  ASSERT_EQ(s.drainage.pc_steps.size(), 200u);  // 50, 100, ..., 10 000 Pa
  EXPECT_DOUBLE_EQ(s.drainage.pc_steps.front(), 50.0);
  EXPECT_DOUBLE_EQ(s.drainage.pc_steps.back(), 10000.0);
  EXPECT_DOUBLE_EQ(s.drainage.surface_tension, 0.0728);
  EXPECT_DOUBLE_EQ(s.equilibrium_tolerance, 0.01);
  EXPECT_EQ(s.drainage.air_faces, drilos::core::face_bit(drilos::core::kFaceZmax));
  EXPECT_EQ(s.drainage.water_faces, drilos::core::face_bit(drilos::core::kFaceZmin));
  EXPECT_EQ(s.lateral, drilos::core::LateralBoundary::kFixed);
  EXPECT_EQ(s.strain, drilos::core::StrainObservable::kSurface);
}

TEST(SimulationSettings, ReadsSectionsAndMaterials) {
  const SimulationSettings s = parse(R"(
[drainage]
pc_first = 100.0
pc_last = 1000.0
pc_step = 100.0
surface_tension = 0.07
air_face = "xmax"
water_face = "xmin"
equilibrium_tolerance = 0.02
rigid = true
bridge_law = "toroidal"
frames = [0, 5]
[dem]
local_damping = 0.2
threads = 1
[materials.matrix]
young = 7.5e6
bond_strength = 900.0
[materials.coating]
young = 1.36e7
bond_strength = 5e8
)");
  EXPECT_EQ(s.drainage.pc_steps.size(), 10u);
  EXPECT_DOUBLE_EQ(s.drainage.surface_tension, 0.07);
  EXPECT_EQ(s.drainage.air_faces, drilos::core::face_bit(drilos::core::kFaceXmax));
  EXPECT_TRUE(s.rigid);
  EXPECT_EQ(s.bridge_law, drilos::core::BridgeLaw::toroidal);
  EXPECT_EQ(s.frames.size(), 2u);
  EXPECT_DOUBLE_EQ(s.dem.local_damping, 0.2);
  EXPECT_DOUBLE_EQ(s.materials[0].young_Pa, 7.5e6);
  EXPECT_DOUBLE_EQ(s.materials[1].bond_strength_Pa, 5e8);
}

TEST(SimulationSettings, UnknownKeyIsAnErrorNamingIt) {
  const std::string e = error_of("[drainage]\npc_stpe = 50.0\n");
  EXPECT_NE(e.find("drainage.pc_stpe"), std::string::npos) << e;
  EXPECT_NE(e.find("test.toml"), std::string::npos) << e;
}

TEST(SimulationSettings, NonIncreasingPressureListIsAnError) {
  const std::string e = error_of("[drainage]\npc_steps = [100.0, 300.0, 200.0]\n");
  EXPECT_FALSE(e.empty());
  EXPECT_NE(e.find("pc"), std::string::npos) << e;
}

TEST(SimulationSettings, MissingOrEqualReservoirFacesAreErrors) {
  EXPECT_NE(error_of("[drainage]\nair_face = \"top\"\n").find("drainage.air_face"), std::string::npos);
  EXPECT_FALSE(error_of("[drainage]\nair_face = \"zmin\"\nwater_face = \"zmin\"\n").empty());
}

TEST(SimulationSettings, AirOnTopAndSidesIsOneFaceMask) {
  using drilos::core::face_bit;
  const SimulationSettings s = parse(R"([drainage]
air_faces = ["zmax", "xmin", "xmax", "ymin", "ymax"]
lateral = "membrane"
)");
  EXPECT_EQ(s.drainage.air_faces, face_bit(drilos::core::kFaceZmax) | face_bit(drilos::core::kFaceXmin) |
                                      face_bit(drilos::core::kFaceXmax) | face_bit(drilos::core::kFaceYmin) |
                                      face_bit(drilos::core::kFaceYmax));
  EXPECT_EQ(s.lateral, drilos::core::LateralBoundary::kMembrane);
  EXPECT_NE(error_of("[drainage]\nair_faces = [\"zmax\", \"top\"]\n").find("drainage.air_faces"), std::string::npos);
  EXPECT_NE(error_of("[drainage]\nair_faces = [\"zmax\", \"zmax\"]\n").find("twice"), std::string::npos);
  EXPECT_FALSE(error_of("[drainage]\nair_faces = [\"zmax\", \"zmin\"]\n").empty());  // shares the water face
  EXPECT_NE(error_of("[drainage]\nlateral = \"loose\"\n").find("drainage.lateral"), std::string::npos);
}

TEST(SimulationSettings, ListAndRangeTogetherIsAnError) {
  EXPECT_FALSE(error_of("[drainage]\npc_steps = [1.0]\npc_step = 5.0\n").empty());
}

TEST(SimulationSettings, NonPositiveStiffnessIsAnError) {
  EXPECT_NE(error_of("[materials.matrix]\nyoung = -1.0\n").find("materials.matrix.young"),
            std::string::npos);
}

TEST(SimulationSettings, WallThroatRadiusDefaultsToMspAndReadsInscribed) {
  EXPECT_EQ(parse("").wall_throat_radius, drilos::core::WallThroatRadius::ms_p);
  EXPECT_EQ(parse("[drainage]\nwall_throat_radius = \"inscribed\"\n").wall_throat_radius,
            drilos::core::WallThroatRadius::inscribed);
  EXPECT_EQ(parse("[drainage]\nwall_throat_radius = \"ms_p\"\n").wall_throat_radius,
            drilos::core::WallThroatRadius::ms_p);
  const std::string e = error_of("[drainage]\nwall_throat_radius = \"msp\"\n");
  EXPECT_NE(e.find("drainage.wall_throat_radius"), std::string::npos) << e;
  EXPECT_NE(e.find("'msp'"), std::string::npos) << e;
  SimulationSettings bad;
  bad.wall_throat_radius = static_cast<drilos::core::WallThroatRadius>(9);
  try {
    drilos::core::validate(bad);
    ADD_FAILURE() << "no error";
  } catch (const drilos::Error& err) {
    EXPECT_NE(std::string(err.what()).find("wall_throat_radius"), std::string::npos) << err.what();
  }
}

TEST(SimulationSettings, TexturalPoresDefaultOffWithThePapersPrimariesAndRejectBadDiameters) {
  const SimulationSettings s = parse("");
  EXPECT_FALSE(s.textural.enabled);
  EXPECT_DOUBLE_EQ(s.textural.coarse_diameter_m, 5.2e-5);
  EXPECT_DOUBLE_EQ(s.textural.fine_diameter_m, 3.0e-5);
  EXPECT_DOUBLE_EQ(s.textural.coating_diameter_m, 1.5e-5);
  const SimulationSettings on = parse("[drainage]\ntextural_pores = true\ntextural_coarse_diameter = 4e-5\n");
  EXPECT_TRUE(on.textural.enabled);
  EXPECT_DOUBLE_EQ(on.textural.coarse_diameter_m, 4e-5);
  const std::string e = error_of("[drainage]\ntextural_fine_diameter = -1e-5\n");
  EXPECT_NE(e.find("textural_fine_diameter"), std::string::npos) << e;
}

TEST(SimulationSettings, PlasticContactsDefaultElasticAndRejectARatioBelowOne) {
  EXPECT_DOUBLE_EQ(parse("").dem.unloading_stiffness_ratio, 1.0);
  EXPECT_DOUBLE_EQ(parse("[dem]\nunloading_stiffness_ratio = 10\n").dem.unloading_stiffness_ratio, 10.0);
  const std::string e = error_of("[dem]\nunloading_stiffness_ratio = 0.5\n");
  EXPECT_NE(e.find("unloading_stiffness_ratio"), std::string::npos) << e;
  EXPECT_NE(e.find("0.5"), std::string::npos) << e;
}

TEST(SimulationSettings, KeptCellsByDefaultAndBadDisplacementsNamed) {
  const SimulationSettings s = parse("");
  EXPECT_DOUBLE_EQ(s.fluid_retriangulate_displacement, 0.5);
  EXPECT_DOUBLE_EQ(s.fluid_geometry_tolerance, 0.02);
  EXPECT_DOUBLE_EQ(parse("[drainage]\nfluid_retriangulate_displacement = 0\n").fluid_retriangulate_displacement, 0.0);
  std::string e = error_of("[drainage]\nfluid_retriangulate_displacement = -0.5\n");
  EXPECT_NE(e.find("fluid_retriangulate_displacement"), std::string::npos) << e;
  EXPECT_NE(e.find("-0.5"), std::string::npos) << e;
  e = error_of("[drainage]\nfluid_geometry_tolerance = 0.2\n");  // above the update displacement, 0.1
  EXPECT_NE(e.find("fluid_geometry_tolerance"), std::string::npos) << e;
  EXPECT_NE(e.find("below fluid_update_displacement"), std::string::npos) << e;
  EXPECT_DOUBLE_EQ(s.fluid_retriangulate_rattler_displacement, 2.0);
  e = error_of("[drainage]\nfluid_retriangulate_rattler_displacement = -1\n");
  EXPECT_NE(e.find("fluid_retriangulate_rattler_displacement"), std::string::npos) << e;
  EXPECT_NE(e.find("-1"), std::string::npos) << e;
}

TEST(SimulationSettings, TomlTextRoundTrips) {
  SimulationSettings s;
  s.drainage.pc_steps = {10.0, 20.5, 40.0};
  s.drainage.water_faces = drilos::core::face_bit(drilos::core::kFaceYmin);
  s.drainage.air_faces = drilos::core::face_bit(drilos::core::kFaceZmax) | drilos::core::face_bit(drilos::core::kFaceXmin);
  s.lateral = drilos::core::LateralBoundary::kMembrane;
  s.strain = drilos::core::StrainObservable::kLaser;
  s.equilibrium_max_steps = 1234;
  s.materials[1].young_Pa = 2.2e7;
  s.materials[0].cohesion_Pa = 400.0;
  s.frames = {1, 2};
  s.wall_throat_radius = drilos::core::WallThroatRadius::inscribed;
  s.textural.enabled = true;
  s.textural.fine_diameter_m = 2.5e-5;
  s.dem.unloading_stiffness_ratio = 7.5;
  s.fluid_retriangulate_displacement = 0.25;
  s.fluid_geometry_tolerance = 0.01;
  s.fluid_retriangulate_rattler_displacement = 3.5;
  const std::string text = drilos::core::settings_toml(s);
  const SimulationSettings back = parse(text);
  EXPECT_EQ(drilos::core::settings_toml(back), text);
  EXPECT_EQ(back.drainage.pc_steps, s.drainage.pc_steps);
  EXPECT_EQ(back.equilibrium_max_steps, 1234);
  EXPECT_EQ(back.wall_throat_radius, drilos::core::WallThroatRadius::inscribed);
  EXPECT_TRUE(back.textural.enabled);
  EXPECT_DOUBLE_EQ(back.textural.fine_diameter_m, 2.5e-5);
  EXPECT_DOUBLE_EQ(back.dem.unloading_stiffness_ratio, 7.5);
  EXPECT_DOUBLE_EQ(back.fluid_retriangulate_displacement, 0.25);
  EXPECT_DOUBLE_EQ(back.fluid_geometry_tolerance, 0.01);
  EXPECT_DOUBLE_EQ(back.fluid_retriangulate_rattler_displacement, 3.5);
  ASSERT_TRUE(back.materials[0].cohesion_Pa.has_value());
  EXPECT_DOUBLE_EQ(*back.materials[0].cohesion_Pa, 400.0);
}

}  // namespace
