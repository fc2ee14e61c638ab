// The report's figures of the re-simulations: Figs. 8–9 with the ± se runs as the simulated
// envelope, Fig. 10 (inter-aggregate section area and tortuosity against pressure head).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "../../../pipeline/src/report_evidence.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/core/drainage_run.hpp"

namespace pl = drilos::pipeline;

namespace {

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("drilos_report_evidence_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// A curve.csv in drilos-simulate's layout (the columns the figures read, in another order
// than drilos-simulate's, with units in the header)
void write_curve(const std::filesystem::path& f, const std::vector<double>& pc, const std::vector<double>& strain,
                 const std::vector<std::string>& area, const std::vector<std::string>& tortuosity) {
  std::ofstream o(f);
  o << "pc [Pa],saturation [1],strain [1],speed_mean [m/s],tortuosity [1],section_inter_area [m2],"
       "cracks_new_tensile_matrix [1],cracks_new_shear_coating [1]\n";
  for (std::size_t k = 0; k < pc.size(); ++k)
    o << pc[k] << ",1," << strain[k] << ",1e-6," << tortuosity[k] << "," << area[k] << "," << k << ",1\n";
}

std::vector<std::vector<double>> read_dat(const std::filesystem::path& f) {
  std::ifstream in(f);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream r(line);
    std::vector<double> v;
    for (std::string w; r >> w;) v.push_back(w == "nan" ? std::nan("") : std::stod(w));
    rows.push_back(v);
  }
  return rows;
}

std::string read_text(const std::filesystem::path& f) {
  std::ifstream in(f);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

pl::evidence::ForestScores scores() { return {{"E"}, {"a"}, {0.9}, {0.8}, {{1.0}}}; }

drilos::calib::MacroParameters target() {
  drilos::calib::MacroParameters t;
  t.a = 1e-5, t.se_a = 1e-6, t.b = 1e-6, t.se_b = 1e-7, t.c = 0.01, t.se_c = 1e-3;
  return t;
}

}  // namespace

TEST(ReportEvidence, FigsEightNineCarryTheStrainOfThePlusAndMinusSeReSimulationsAtTheMeanRunsPressures) {
  const auto dir = fresh_dir("fig89");
  const std::vector<double> pc = {300, 600, 900};
  write_curve(dir / "mean.csv", pc, {1e-3, 2e-3, 2.5e-3}, {"1e-7", "1e-7", "1e-7"}, {"1.5", "1.5", "1.5"});
  write_curve(dir / "plus.csv", pc, {1.2e-3, 2.4e-3, 3e-3}, {"1e-7", "1e-7", "1e-7"}, {"1.5", "1.5", "1.5"});
  write_curve(dir / "minus.csv", pc, {0.8e-3, 1.6e-3, 2e-3}, {"1e-7", "1e-7", "1e-7"}, {"1.5", "1.5", "1.5"});
  std::ostringstream md;
  pl::evidence::figures(md, dir / "fig", "matrix", scores(), {dir / "mean.csv", dir / "plus.csv", dir / "minus.csv"},
                        target(), {});
  const auto rows = read_dat(dir / "fig" / "matrix_fig89.dat");
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& r : rows) ASSERT_EQ(r.size(), 9u);
  // pc, strain of the mean run, speed, new cracks (tensile matrix k + shear coating 1)
  EXPECT_DOUBLE_EQ(rows[1][0], 600);
  EXPECT_DOUBLE_EQ(rows[1][1], 2e-3);
  EXPECT_DOUBLE_EQ(rows[2][3], 3.0);
  // empirical bilinear at 600 Pa: below x* = 0.01 / 9e-6 = 1111 Pa, a x = 6e-3; ± se: (a ∓ se_a) x
  EXPECT_DOUBLE_EQ(rows[1][4], 6e-3);
  EXPECT_NEAR(rows[1][5], 5.4e-3, 1e-15);
  EXPECT_NEAR(rows[1][6], 6.6e-3, 1e-15);
  // the envelope: + se run, − se run
  EXPECT_DOUBLE_EQ(rows[2][7], 3e-3);
  EXPECT_DOUBLE_EQ(rows[2][8], 2e-3);
  const std::string script = read_text(dir / "fig" / "matrix_fig89.gp");
  EXPECT_NE(script.find("using 1:8:9 with filledcurves"), std::string::npos) << script;

  // Without the − se run: no envelope (NaN columns, no band in the script)
  std::ostringstream md2;
  pl::evidence::figures(md2, dir / "fig", "matrix", scores(), {dir / "mean.csv", dir / "plus.csv", dir / "none.csv"},
                        target(), {});
  const auto rows2 = read_dat(dir / "fig" / "matrix_fig89.dat");
  EXPECT_TRUE(std::isnan(rows2[0][7]) && std::isnan(rows2[0][8]));
  EXPECT_EQ(read_text(dir / "fig" / "matrix_fig89.gp").find("1:8:9"), std::string::npos);

  // A ± se run on other pressure steps is an error naming its file
  write_curve(dir / "other.csv", {300, 600, 1200}, {0, 0, 0}, {"0", "0", "0"}, {"1", "1", "1"});
  try {
    std::ostringstream md3;
    pl::evidence::figures(md3, dir / "fig", "matrix", scores(), {dir / "mean.csv", dir / "other.csv", dir / "minus.csv"},
                          target(), {});
    FAIL() << "no error";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("other.csv"), std::string::npos) << e.what();
  }
  // A field that is not a number names the file, line and column
  write_curve(dir / "bad.csv", pc, {1e-3, 2e-3, 2.5e-3}, {"1e-7", "fast", "1e-7"}, {"1.5", "1.5", "1.5"});
  try {
    std::ostringstream md4;
    pl::evidence::figures(md4, dir / "fig", "matrix", scores(), {dir / "bad.csv", dir / "plus.csv", dir / "minus.csv"},
                          target(), {});
    FAIL() << "no error";
  } catch (const drilos::Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("bad.csv"), std::string::npos) << w;
    EXPECT_NE(w.find("line 3"), std::string::npos) << w;
    EXPECT_NE(w.find("'fast'"), std::string::npos) << w;
  }
  std::filesystem::remove_all(dir);
}

TEST(ReportEvidence, FigTenTabulatesSectionAreaAndTortuosityOfEachStageAndLeavesOutStagesWithoutThem) {
  const auto dir = fresh_dir("fig10");
  const std::vector<double> pc = {300, 600, 900};
  write_curve(dir / "m.csv", pc, {0, 0, 0}, {"4e-7", "3e-7", "5e-7"}, {"1.6", "1.7", "nan"});
  write_curve(dir / "c.csv", pc, {0, 0, 0}, {"nan", "nan", "nan"}, {"nan", "nan", "nan"});  // observables off
  std::ostringstream md;
  pl::evidence::pore_structure(md, dir / "fig", {"matrix", "coated", "missing"},
                               {dir / "m.csv", dir / "c.csv", dir / "none.csv"}, {});
  const std::string s = md.str();
  EXPECT_NE(s.find("| matrix | 4e-07 | 5e-07 | 1.25 | 1.6 | – |"), std::string::npos) << s;
  EXPECT_EQ(s.find("| coated"), std::string::npos) << s;
  EXPECT_EQ(s.find("missing"), std::string::npos) << s;
  const auto rows = read_dat(dir / "fig" / "matrix_fig10.dat");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_DOUBLE_EQ(rows[1][1], 3e-7);
  EXPECT_DOUBLE_EQ(rows[1][2], 1.7);
  EXPECT_FALSE(std::filesystem::exists(dir / "fig" / "coated_fig10.dat"));
  EXPECT_TRUE(std::filesystem::exists(dir / "fig" / "fig10.gp"));
  // No stage with the observables: no section at all
  std::ostringstream none;
  pl::evidence::pore_structure(none, dir / "fig2", {"coated"}, {dir / "c.csv"}, {});
  EXPECT_TRUE(none.str().empty());
  std::filesystem::remove_all(dir);
}

TEST(ReportEvidence, TheModelLineSaysWhichDrainageModelTheSimulationsRan) {
  const auto dir = fresh_dir("model");
  const auto run_h5 = dir / "run.h5";
  const auto line_for = [&](const drilos::core::SimulationSettings& s) {
    {
      auto f = drilos::h5::File::create(run_h5);
      f.set_attr("/", "settings_toml", drilos::core::settings_toml(s));
    }
    std::ostringstream md;
    pl::evidence::model(md, run_h5);
    return md.str();
  };
  drilos::core::SimulationSettings s;
  s.lateral = drilos::core::LateralBoundary::kMembrane;
  s.equilibrium_max_steps = 5000;
  const std::string off = line_for(s);
  EXPECT_NE(off.find("textural pores off"), std::string::npos) << off;
  EXPECT_NE(off.find("sides membrane"), std::string::npos) << off;
  EXPECT_NE(off.find("at most 5000 DEM steps"), std::string::npos) << off;
  EXPECT_NE(off.find("contacts between aggregates elastic (JCFpm)"), std::string::npos) << off;
  s.textural.enabled = true;
  s.textural.fine_diameter_m = 2.5e-5;
  s.drainage.trapping = false;
  s.dem.unloading_stiffness_ratio = 10.0;
  const std::string on = line_for(s);
  EXPECT_NE(on.find("contacts between aggregates plastic (unloading stiffness × 10"), std::string::npos) << on;
  EXPECT_NE(on.find("textural pores on (real primaries 0.052 / 0.025 / 0.015 mm"), std::string::npos) << on;
  EXPECT_NE(on.find("trapping off"), std::string::npos) << on;
  std::ostringstream none;
  pl::evidence::model(none, dir / "absent.h5");
  EXPECT_TRUE(none.str().empty());
}

TEST(ReportEvidence, TheSweepResponseNamesTheDrawsBegunAgainWithASmallerTimeStep) {
  std::vector<pl::SimulationRecord> recs(3);
  for (std::size_t k = 0; k < recs.size(); ++k) {
    recs[k].index = static_cast<std::int64_t>(k);
    recs[k].a = 1e-5 * (1.0 + 0.1 * static_cast<double>(k)), recs[k].b = 1e-6, recs[k].c = 0.01;
    recs[k].pc = {100.0, 200.0};
  }
  std::ostringstream none;
  pl::evidence::response(none, recs, target());
  EXPECT_EQ(none.str().find("begun again"), std::string::npos) << none.str();
  recs[2].dt_halvings = 1;
  std::ostringstream one;
  pl::evidence::response(one, recs, target());
  EXPECT_NE(one.str().find("1 of 3 draws stopped on an exploding motion and were begun again with half the DEM time "
                           "step's safety factor"),
            std::string::npos)
      << one.str();
  EXPECT_NE(one.str().find("draw 2."), std::string::npos) << one.str();
}
