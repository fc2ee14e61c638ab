// Determinism and persistence (diagnostics.cpp state_hash, state_io.cpp): the same run
// gives the same hash, with 1 or 2 threads; save → load → continue gives the hash of the
// uninterrupted run; bad files are reported.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "../../support/dem_scenes.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/core/dem.hpp"

using namespace drilos;
using namespace drilos::core;

namespace {

// A bonded packing crushed by the top wall moving down: bonds break (tensile and shear),
// contacts open and close, neighbour lists are rebuilt.
using test::Crush;
using test::crush_start;
Crush crush_scene(int threads, bool rebond) { return test::crush_scene({.threads = threads, .rebond = rebond}); }

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("drilos_dem_" + name + "_" + std::to_string(::getpid()) + ".h5");
}

}  // namespace

TEST(Determinism, SameRunSameHashAndIndependentOfThreadCount) {
  std::uint64_t first = 0;
  for (int threads : {1, 1, 2}) {
    const Crush c = crush_scene(threads, false);
    State s = crush_start(c);
    steps(c.model, s, 300);
    if (threads == 1 && first == 0) {
      first = state_hash(s);
      // the scenario must exercise what it claims
      EXPECT_GT(s.cracks.size(), 10u);
      EXPECT_GT(s.n_neighbour_rebuilds, 2);
      bool tensile = false, shear = false;
      for (const auto& cr : s.cracks) (cr.mode == CrackMode::kTensile ? tensile : shear) = true;
      EXPECT_TRUE(tensile && shear);
    } else {
      EXPECT_EQ(state_hash(s), first) << threads << " threads";
    }
  }
}

TEST(Determinism, HashSeesEveryChange) {
  const Crush c = crush_scene(1, false);
  State s = crush_start(c);
  steps(c.model, s, 5);
  const std::uint64_t h = state_hash(s);
  State t = s;
  t.velocity[17].x() = std::nextafter(t.velocity[17].x(), 1.0);
  EXPECT_NE(state_hash(t), h);
  t = s;
  t.contacts.shear_force[3].y() += 1e-30;
  EXPECT_NE(state_hash(t), h);
  t = s;
  t.walls[5].position_m += 1e-15;
  EXPECT_NE(state_hash(t), h);
}

TEST(StateIo, SaveLoadContinueReproducesTheUninterruptedRunBitForBit) {
  for (bool rebond : {false, true}) {
    const Crush c = crush_scene(1, rebond);
    State a = crush_start(c);
    steps(c.model, a, 300);
    State b = crush_start(c);
    steps(c.model, b, 150);
    const auto path = temp_file(rebond ? "rebond" : "plain");
    save_state(b, path);
    State loaded = load_state(c.model, path);
    std::filesystem::remove(path);
    EXPECT_EQ(state_hash(loaded), state_hash(b)) << "load restores the saved state";
    EXPECT_EQ(loaded.cracks.size(), b.cracks.size());
    steps(c.model, loaded, 150);
    EXPECT_EQ(state_hash(loaded), state_hash(a)) << "rebond " << rebond;
    EXPECT_GT(a.cracks.size(), b.cracks.size()) << "bonds also break after the restart";
  }
}

TEST(StateIo, PlasticContactsSaveLoadContinueBitForBitOnAnyThreadCount) {
  // The plastic penetrations are state: saved, loaded, and the same on 1 and 2 threads
  const auto scene = [](int threads) { return test::crush_scene({.threads = threads, .unloading_ratio = 4.0}); };
  const Crush c = scene(1);
  State a = crush_start(c);
  steps(c.model, a, 300);
  const auto& dp = a.contacts.plastic_penetration;
  EXPECT_GT(std::count_if(dp.begin(), dp.end(), [](double d) { return d > 0.0; }), 10) << "plastic contacts in the scene";
  const Crush c2 = scene(2);
  State two = crush_start(c2);
  steps(c2.model, two, 300);
  EXPECT_EQ(state_hash(two), state_hash(a)) << "2 threads";
  State b = crush_start(c);
  steps(c.model, b, 150);
  const auto path = temp_file("plastic");
  save_state(b, path);
  State loaded = load_state(c.model, path);
  std::filesystem::remove(path);
  EXPECT_EQ(loaded.contacts.plastic_penetration, b.contacts.plastic_penetration);
  steps(c.model, loaded, 150);
  EXPECT_EQ(state_hash(loaded), state_hash(a)) << "continued after the restart";
  // and the plastic law changes the run (the hash sees the plastic state)
  const Crush elastic = test::crush_scene({.threads = 1});
  State e = crush_start(elastic);
  steps(elastic.model, e, 300);
  EXPECT_NE(state_hash(e), state_hash(a));
}

TEST(StateIo, StateLivesInAGroupOfAnOpenFile) {
  const Crush c = crush_scene(1, false);
  State s = crush_start(c);
  steps(c.model, s, 20);
  const auto path = temp_file("group");
  {
    auto f = h5::File::create(path);
    f.write<double>("other/data", std::vector<double>{1.0, 2.0});
    save_state(s, f, "checkpoint/dem");
  }
  const auto f = h5::File::open(path);
  EXPECT_EQ(state_hash(load_state(c.model, f, "checkpoint/dem")), state_hash(s));
  EXPECT_EQ(f.attr_string("checkpoint/dem/particles/position", "unit"), "m");
  std::filesystem::remove(path);
}

TEST(StateIo, WrongModelOrMissingDataIsAnError) {
  const Crush c = crush_scene(1, false);
  State s = crush_start(c);
  const auto path = temp_file("bad");
  save_state(s, path);
  // another model (fewer particles)
  const Packing small = test::two_spheres(1e-3, 1e-3, 3e-3);
  const Model other = make_model(small, {MaterialParams{}});
  try {
    load_state(other, path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("n_particles"), std::string::npos) << e.what();
  }
  // a missing group, then a missing dataset
  EXPECT_THROW(load_state(c.model, path, "nope"), Error);
  {
    auto f = h5::File::create(path);
    f.create_group("dem_state");
    f.set_attr("dem_state", "n_particles", static_cast<std::int64_t>(c.model.n_particles));
    f.set_attr("dem_state", "n_bonds", static_cast<std::int64_t>(c.model.n_bonds()));
  }
  try {
    load_state(c.model, path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("particles/position"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}
