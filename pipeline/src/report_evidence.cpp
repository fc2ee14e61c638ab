// The report's evidence sections (report_evidence.hpp).
#include "report_evidence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/csv_table.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/base/toml_config.hpp"
#include "drilos/core/drainage_run.hpp"
#include "text_out.hpp"

namespace drilos::pipeline::evidence {

using text::sig;

namespace {

constexpr const char* kMacro[3] = {"a", "b", "c"};

std::array<double, 3> mean_of(const calib::MacroParameters& e) { return {e.a, e.b, e.c}; }
std::array<double, 3> se_of(const calib::MacroParameters& e) { return {e.se_a, e.se_b, e.se_c}; }

// The bilinear curve of the paper (§2.6): a x below x* = c / (a − b), b x + c above.
double bilinear(double a, double b, double c, double x) {
  const double xs = a != b ? c / (a - b) : 0.0;
  return x < xs ? a * x : b * x + c;
}

// Columns of a curve.csv by header name (names without their unit).
struct Curve {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  const std::vector<double>* column(const std::string& name) const {
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] == name) return &columns[k];
    return nullptr;
  }
};

// A curve.csv (CsvTable: the file, line and column of a bad field in the message). Fields
// that are empty or "nan" (a quantity a step did not measure) become NaN.
Curve read_curve(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path))
    fail(path.string(), "report", "a file that does not exist", "the re-simulation's curve.csv");
  const CsvTable t = CsvTable::read(path);
  Curve c;
  for (const auto& h : t.header) c.names.push_back(h.substr(0, h.find(" [")));
  c.columns.resize(c.names.size());
  for (std::size_t row = 0; row < t.rows.size(); ++row)
    for (std::size_t k = 0; k < c.columns.size(); ++k) {
      const std::string& f = t.text(row, static_cast<int>(k));
      char* end = nullptr;
      const double v = std::strtod(f.c_str(), &end);
      if (f.empty() || end != f.c_str() + f.size()) {
        if (!f.empty() && f != "nan" && f != "NaN" && f != "-nan")
          t.fail_at(row, static_cast<int>(k), "'" + f + "'", "a number");
        c.columns[k].push_back(std::numeric_limits<double>::quiet_NaN());
      } else {
        c.columns[k].push_back(v);
      }
    }
  return c;
}

}  // namespace

void render(std::ostream& md, const std::filesystem::path& dir, const std::string& script, const std::string& png,
            const std::string& caption, const std::filesystem::path& gnuplot) {
  if (gnuplot.empty()) return;
  const std::string cmd = "cd '" + dir.string() + "' && '" + gnuplot.string() + "' '" + script + "'";
  if (std::system(cmd.c_str()) == 0) md << "\n![" << caption << "](figures/" << png << ")\n";
  else md << "\n(gnuplot failed on figures/" << script << ")\n";
}

void model(std::ostream& md, const std::filesystem::path& run_h5) {
  if (!std::filesystem::exists(run_h5)) return;
  const std::string text = h5::File::open(run_h5).attr_string("/", "settings_toml");
  auto doc = ConfigFile::parse(text, run_h5.string() + ": settings_toml");
  core::SimulationSettings s;
  core::read_simulation_settings(doc, s);
  static const char* const kFace[6] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
  const auto faces = [](std::uint8_t mask) {
    std::string out;
    for (int f = 0; f < 6; ++f)
      if (mask & core::face_bit(f)) out += (out.empty() ? "" : ", ") + std::string(kFace[f]);
    return out;
  };
  const core::TexturalPores& t = s.textural;
  md << "\nModel (the re-simulation's settings): air at " << faces(s.drainage.air_faces) << ", water at "
     << faces(s.drainage.water_faces) << "; sides " << core::lateral_name(s.lateral) << "; strain from the "
     << (s.strain == core::StrainObservable::kSurface ? "whole top surface" : "laser lines") << "; trapping "
     << (s.drainage.trapping ? "on" : "off") << "; textural pores "
     << (t.enabled ? "on (real primaries " + sig(t.coarse_diameter_m * 1e3, 3) + " / " + sig(t.fine_diameter_m * 1e3, 3) +
                         " / " + sig(t.coating_diameter_m * 1e3, 3) +
                         " mm in the coarse and fine aggregates and the coating, docs/physics.md § 4)"
                   : std::string("off (the resolved pores inside the aggregates drain)"))
     << "; pendular bridges " << (s.bridges ? "on" : "off") << "; contacts between aggregates "
     << (s.dem.unloading_stiffness_ratio > 1.0
             ? "plastic (unloading stiffness × " + sig(s.dem.unloading_stiffness_ratio, 3) + ", docs/physics.md § 2)"
             : std::string("elastic (JCFpm)"))
     << "; at most " << s.equilibrium_max_steps
     << " DEM steps per pressure step.\n";
}

void range_finding(std::ostream& md, const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) return;
  auto doc = ConfigFile::load(path);
  const auto root = doc.root();
  auto range = [&](const char* name) {
    const auto t = doc.table(name);
    return "E " + sig(t.require<double>("young_min"), 3) + " … " + sig(t.require<double>("young_max"), 3) +
           " Pa, σt " + sig(t.require<double>("bond_strength_min"), 3) + " … " +
           sig(t.require<double>("bond_strength_max"), 3) + " Pa";
  };
  const bool reached = root.require<bool>("reached");
  md << "\n### Range finding\n\n"
     << "Original ranges: " << range("original") << "; found: " << range("found") << " ("
     << root.require<std::int64_t>("rounds") << " widening round(s)"
     << (root.require<bool>("at_limits") ? ", stopped at the preset's limits" : "") << ").\n\n"
     << "| | target (mean ± se) | probes' span | inside |\n|---|---|---|---|\n";
  const auto target = doc.table("target");
  for (const char* m : kMacro) {
    const auto t = target.sub(m);
    const auto span = t.require<std::vector<double>>("span");
    md << "| " << m << " | " << sig(t.require<double>("mean")) << " ± " << sig(t.require<double>("se")) << " | "
       << (span.size() == 2 ? sig(span[0]) + " … " + sig(span[1]) : "–") << " | "
       << (t.require<bool>("inside") ? "yes" : "**no**") << " |\n";
  }
  const auto near = root.require<std::vector<double>>("nearest_macro");
  const auto at = root.require<std::vector<double>>("nearest_params");
  if (reached) {
    md << "\nEvery target lies inside the response of the found ranges.\n";
  } else {
    md << "\n**The targets are not all reachable within these ranges.** Nearest probe (Eq. 8 objective "
       << sig(100.0 * root.require<double>("nearest_objective")) << " %): E " << sig(at.at(0)) << " Pa, σt "
       << sig(at.at(1)) << " Pa → a " << sig(near.at(0)) << ", b " << sig(near.at(1)) << ", c " << sig(near.at(2))
       << ".";
    // Eq. 8 sums relative errors: a response near zero scores ~100 %, one of the wrong sign
    // more, so the "nearest" probe can be the stiffest corner
    if (root.require<double>("nearest_objective") > 0.95)
      md << " (Eq. 8 gives a response near zero about 100 % and one of the wrong sign more, so this probe is "
            "the least wrong by that measure, not the closest in every value: the nearest draw per value is "
            "under § Sweep response.)";
    md << "\n";
  }
}

std::array<bool, 3> response(std::ostream& md, const std::vector<SimulationRecord>& records,
                             const calib::MacroParameters& emp, const std::vector<std::string>& input_names) {
  std::array<double, 3> lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  std::int64_t n_ok = 0, capped_draws = 0, capped_steps = 0, steps = 0, n_negative_b = 0;
  std::vector<std::int64_t> halved;  // draws begun again with a smaller time step
  const auto t = mean_of(emp), se = se_of(emp);
  std::array<const SimulationRecord*, 3> nearest{};  // per macro parameter, the usable draw nearest its target
  for (const auto& r : records) {
    steps += static_cast<std::int64_t>(r.pc.size());
    capped_steps += r.n_unconverged;
    capped_draws += r.n_unconverged > 0 ? 1 : 0;
    if (r.dt_halvings > 0) halved.push_back(r.index);
    if (r.status != RunStatus::ok) continue;
    ++n_ok;
    n_negative_b += r.b < 0.0 ? 1 : 0;
    const std::array<double, 3> m = {r.a, r.b, r.c};
    for (std::size_t k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], m[k]), hi[k] = std::max(hi[k], m[k]);
      const std::array<double, 3> n = nearest[k] ? std::array<double, 3>{nearest[k]->a, nearest[k]->b, nearest[k]->c}
                                                 : std::array<double, 3>{};
      if (!nearest[k] || std::abs(m[k] - t[k]) < std::abs(n[k] - t[k])) nearest[k] = &r;
    }
  }
  md << "\n### Sweep response against the targets\n\n| | target (mean ± se) | sweep span (" << n_ok
     << " usable draws) | target inside |\n|---|---|---|---|\n";
  std::array<bool, 3> inside{};
  for (std::size_t k = 0; k < 3; ++k) {
    inside[k] = n_ok > 0 && t[k] + se[k] >= lo[k] && t[k] - se[k] <= hi[k];
    md << "| " << kMacro[k] << " | " << sig(t[k]) << " ± " << sig(se[k]) << " | "
       << (n_ok > 0 ? sig(lo[k]) + " … " + sig(hi[k]) : "–") << " | " << (inside[k] ? "yes" : "**no**") << " |\n";
  }
  // Each target out of reach: on which side, how far, the nearest draw and where it is
  bool first = true;
  for (std::size_t k = 0; k < 3 && n_ok > 0; ++k) {
    if (inside[k]) continue;
    if (first) md << "\nOut of the sweep's reach:\n\n";
    first = false;
    const SimulationRecord& r = *nearest[k];
    const double v = k == 0 ? r.a : (k == 1 ? r.b : r.c);
    const bool above = t[k] - se[k] > hi[k];
    md << "- **" << kMacro[k] << "**: the target lies " << (above ? "above" : "below") << " every usable draw; the nearest, "
       << sig(v) << ", is " << sig(std::abs(v - t[k]) / se[k], 3) << " se from the mean (draw " << r.index;
    for (std::size_t q = 0; q < r.params.size(); ++q) {
      md << ", ";
      if (q < input_names.size()) md << input_names[q];
      else md << "parameter " << q;
      md << " " << sig(r.params[q], 3);
    }
    md << ").";
    if (k == 1 && t[k] > 0.0 && n_negative_b > 0)
      md << " b < 0 in " << n_negative_b << " of " << n_ok
         << " draws: the simulated sample swells back after air entry where the measured one keeps shrinking.";
    md << "\n";
  }
  md << "\nEquilibrium: " << capped_steps << " of " << steps << " pressure steps hit the DEM step cap (in "
     << capped_draws << " of " << records.size() << " draws); the others reached the equilibrium criteria.\n";
  if (!halved.empty()) {
    md << "\n" << halved.size() << " of " << records.size()
       << " draws stopped on an exploding motion and were begun again with half the DEM time step's safety factor "
          "(once or twice; `draws/dt_halvings` in the sweep file): draw";
    for (std::size_t q = 0; q < halved.size(); ++q) md << (q ? ", " : " ") << halved[q];
    md << ".\n";
  }
  return inside;
}

void misses(std::ostream& md, const std::array<double, 3>& resimulated, const std::array<double, 3>& predicted,
            const calib::MacroParameters& emp, const std::array<bool, 3>& in_sweep, double objective) {
  const auto t = mean_of(emp), se = se_of(emp);
  bool first = true;
  for (std::size_t k = 0; k < 3; ++k) {
    if (std::abs(resimulated[k] - t[k]) <= se[k]) continue;
    if (first) md << "\nWhy the re-simulated values outside the mean ± se missed:\n\n";
    first = false;
    md << "- **" << kMacro[k] << "**: ";
    if (!in_sweep[k])
      md << "out of the sweep's reach (no draw within the target's mean ± se; § Sweep response).";
    else if (std::abs(predicted[k] - t[k]) <= se[k])
      md << "inside the sweep's span, and the forest predicted " << sig(predicted[k])
         << " at the optimum (within se); the re-simulation gives " << sig(resimulated[k])
         << ": the forest's error at that point.";
    else
      md << "inside the sweep's span, but the forest's prediction at the optimum, " << sig(predicted[k]) << ", is "
         << sig(std::abs(predicted[k] - t[k]) / se[k], 3)
         << " se from the mean too: the Eq. 8 optimum trades it against the other values (objective "
         << sig(100.0 * objective, 3) << " %).";
    md << "\n";
  }
}

void figures(std::ostream& md, const std::filesystem::path& fig_dir, const std::string& stage,
             const ForestScores& forest, const std::array<std::filesystem::path, 3>& resim_curves,
             const calib::MacroParameters& emp, const std::filesystem::path& gnuplot) {
  std::filesystem::create_directories(fig_dir);
  // Fig. 7: per output, R² test and OOB, and the MDI importance of each input, as bars
  {
    std::ostringstream dat, gp;
    dat << "# output  R2_test  R2_oob";
    for (const auto& n : forest.inputs) dat << "  MDI_" << n;
    dat << "\n";
    for (std::size_t o = 0; o < forest.outputs.size(); ++o) {
      dat << forest.outputs[o] << " " << text::num(forest.r2_test[o]) << " " << text::num(forest.r2_oob[o]);
      for (double v : forest.mdi[o]) dat << " " << text::num(v);
      dat << "\n";
    }
    write_text_atomic(fig_dir / (stage + "_fig7.dat"), dat.str());
    gp << "set terminal pngcairo size 900,500\nset output '" << stage << "_fig7.png'\n"
       << "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.8 border -1\n"
       << "set yrange [-0.2:1.05]\nset grid ytics\nset key outside right\nset title '" << stage
       << ": forest R^2 and importances (paper Fig. 7)'\n"
       << "plot '" << stage << "_fig7.dat' using 2:xtic(1) title 'R^2 test', '' using 3 title 'R^2 OOB'";
    for (std::size_t i = 0; i < forest.inputs.size(); ++i)
      gp << ", '' using " << 4 + i << " title 'importance " << forest.inputs[i] << "'";
    gp << "\n";
    write_text_atomic(fig_dir / (stage + "_fig7.gp"), gp.str());
    render(md, fig_dir, stage + "_fig7.gp", stage + "_fig7.png", stage + ": R² and importances (Fig. 7)", gnuplot);
  }
  // Figs. 8–9: the re-simulation per pressure step, with the empirical bilinear curve ± se and
  // the re-simulations at the mean ± se parameters as the simulation's envelope
  if (!std::filesystem::exists(resim_curves[0])) return;
  const Curve c = read_curve(resim_curves[0]);
  const auto* pc = c.column("pc");
  const auto* strain = c.column("strain");
  const auto* speed = c.column("speed_mean");
  if (pc == nullptr || strain == nullptr || speed == nullptr)
    fail(resim_curves[0].string(), "header", "no pc, strain or speed_mean column", "a drilos-simulate curve.csv");
  // The ± se runs' strain at the mean run's pressures (same pressure steps: same settings)
  std::array<std::vector<double>, 2> bound;
  bool envelope = true;
  for (std::size_t k = 1; k < 3 && envelope; ++k) {
    if (!std::filesystem::exists(resim_curves[k])) {
      envelope = false;
      break;
    }
    const Curve e = read_curve(resim_curves[k]);
    const auto* epc = e.column("pc");
    const auto* es = e.column("strain");
    if (epc == nullptr || es == nullptr || *epc != *pc)
      fail(resim_curves[k].string(), "pc column", "other pressure steps than " + resim_curves[0].string(),
           "the pressure steps of the re-simulation at the mean");
    bound[k - 1] = *es;
  }
  const char* crack_cols[4] = {"cracks_new_tensile_matrix", "cracks_new_tensile_coating", "cracks_new_shear_matrix",
                               "cracks_new_shear_coating"};
  std::ostringstream dat, gp;
  dat << "# pc [Pa], strain [-], mean particle speed [m/s], new cracks [-], empirical bilinear: mean, -se, +se [-],"
         " simulated strain at the mean + se and mean - se parameters [-] (nan: not run)\n";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < pc->size(); ++k) {
    double cracks = 0.0;
    for (const char* col : crack_cols)
      if (const auto* v = c.column(col); v != nullptr && std::isfinite((*v)[k])) cracks += (*v)[k];
    const double x = (*pc)[k];
    dat << text::num(x) << " " << text::num((*strain)[k]) << " " << text::num((*speed)[k]) << " " << text::num(cracks)
        << " " << text::num(bilinear(emp.a, emp.b, emp.c, x)) << " "
        << text::num(bilinear(emp.a - emp.se_a, emp.b - emp.se_b, emp.c - emp.se_c, x)) << " "
        << text::num(bilinear(emp.a + emp.se_a, emp.b + emp.se_b, emp.c + emp.se_c, x)) << " "
        << text::num(envelope ? bound[0][k] : nan) << " " << text::num(envelope ? bound[1][k] : nan) << "\n";
  }
  write_text_atomic(fig_dir / (stage + "_fig89.dat"), dat.str());
  const std::string d = "'" + stage + "_fig89.dat'";
  gp << "set terminal pngcairo size 900,900\nset output '" << stage << "_fig89.png'\nset multiplot layout 3,1 title '"
     << stage << ": re-simulation at the calibrated micro parameters (paper Figs. 8-9)'\n"
     << "set xlabel 'pressure head [Pa]'\nset grid\nset key top left\n"
     << "set ylabel 'true strain [-]'\nplot " << d << " using 1:6:7 with filledcurves lc rgb '#dddddd' title 'empirical ± se', ";
  if (envelope)
    gp << d << " using 1:8:9 with filledcurves lc rgb '#9ecae1' fs transparent solid 0.5 title 'simulation at mean ± se', ";
  gp << d << " using 1:5 with lines lw 2 dt 2 title 'empirical bilinear', " << d
     << " using 1:2 with linespoints lw 2 title 'simulation at the mean'\n"
     << "set ylabel 'mean particle speed [m/s]'\nset logscale y\nplot " << d << " using 1:3 with linespoints notitle\n"
     << "unset logscale y\nset ylabel 'new cracks per step [-]'\nplot " << d << " using 1:4 with boxes notitle\n"
     << "unset multiplot\n";
  write_text_atomic(fig_dir / (stage + "_fig89.gp"), gp.str());
  render(md, fig_dir, stage + "_fig89.gp", stage + "_fig89.png",
         stage + ": strain, particle speed and cracks per step (Figs. 8–9)", gnuplot);
}

void pore_structure(std::ostream& md, const std::filesystem::path& fig_dir, const std::vector<std::string>& stages,
                    const std::vector<std::filesystem::path>& curves, const std::filesystem::path& gnuplot) {
  const auto any_finite = [](const std::vector<double>* v) {
    return v != nullptr && std::any_of(v->begin(), v->end(), [](double x) { return std::isfinite(x); });
  };
  std::ostringstream table, gp;
  std::vector<std::string> drawn;
  for (std::size_t s = 0; s < stages.size() && s < curves.size(); ++s) {
    if (!std::filesystem::exists(curves[s])) continue;
    const Curve c = read_curve(curves[s]);
    const auto* pc = c.column("pc");
    const auto* area = c.column("section_inter_area");
    const auto* tort = c.column("tortuosity");
    if (pc == nullptr || pc->empty() || !(any_finite(area) || any_finite(tort))) continue;
    const auto at = [](const std::vector<double>* v, std::size_t k) {
      return v != nullptr && k < v->size() ? (*v)[k] : std::numeric_limits<double>::quiet_NaN();
    };
    std::ostringstream dat;
    dat << "# " << stages[s] << " re-simulation at the mean: pc [Pa], inter-aggregate section area [m2], tortuosity [-]\n";
    for (std::size_t k = 0; k < pc->size(); ++k)
      dat << text::num((*pc)[k]) << " " << text::num(at(area, k)) << " " << text::num(at(tort, k)) << "\n";
    write_text_atomic(fig_dir / (stages[s] + "_fig10.dat"), dat.str());
    const std::size_t last = pc->size() - 1;
    table << "| " << stages[s] << " | " << sig(at(area, 0)) << " | " << sig(at(area, last)) << " | "
          << sig(at(area, last) / at(area, 0), 3) << " | " << sig(at(tort, 0), 4) << " | " << sig(at(tort, last), 4) << " |\n";
    drawn.push_back(stages[s]);
  }
  if (drawn.empty()) return;
  md << "\n## Inter-aggregate pores and tortuosity (paper Fig. 10)\n\nRe-simulations at the mean: pore area between "
        "the aggregates on the mid-height section and the geometric tortuosity of the pore network, top to bottom, "
        "at the first and the last pressure step.\n\n"
     << "| stage | section area first [m²] | last [m²] | last / first | tortuosity first [-] | last [-] |\n"
     << "|---|---|---|---|---|---|\n" << table.str();
  std::filesystem::create_directories(fig_dir);
  gp << "set terminal pngcairo size 900,700\nset output 'fig10.png'\nset multiplot layout 2,1 title "
        "'inter-aggregate section area and tortuosity (paper Fig. 10)'\nset xlabel 'pressure head [Pa]'\nset grid\n"
        "set key top left\nset ylabel 'section area [m^2]'\nplot ";
  for (std::size_t k = 0; k < drawn.size(); ++k)
    gp << (k ? ", " : "") << "'" << drawn[k] << "_fig10.dat' using 1:2 with linespoints title '" << drawn[k] << "'";
  gp << "\nset ylabel 'tortuosity [-]'\nplot ";
  for (std::size_t k = 0; k < drawn.size(); ++k)
    gp << (k ? ", " : "") << "'" << drawn[k] << "_fig10.dat' using 1:3 with linespoints title '" << drawn[k] << "'";
  gp << "\nunset multiplot\n";
  write_text_atomic(fig_dir / "fig10.gp", gp.str());
  render(md, fig_dir, "fig10.gp", "fig10.png", "inter-aggregate section area and tortuosity (Fig. 10)", gnuplot);
}

void throat_classes(std::ostream& md, const std::filesystem::path& fig_dir, const std::vector<std::string>& stages,
                    const std::vector<std::filesystem::path>& run_files, const std::filesystem::path& gnuplot) {
  static const char* kClass[4] = {"P1 > 1e-4 m", "P2 1e-5 … 1e-4 m", "P3 1.3e-6 … 1e-5 m", "P4 < 1.3e-6 m"};
  std::vector<std::string> names;
  std::vector<std::vector<std::int64_t>> counts;
  for (std::size_t k = 0; k < stages.size() && k < run_files.size(); ++k) {
    if (!std::filesystem::exists(run_files[k])) continue;
    auto c = h5::File::open(run_files[k]).read<std::int64_t>("run/throat_class_count");
    if (c.size() != 4)
      fail(run_files[k].string(), "run/throat_class_count", std::to_string(c.size()) + " values", "4 (P1–P4)");
    names.push_back(stages[k]);
    counts.push_back(std::move(c));
  }
  if (names.empty()) return;
  md << "\n## Throat-size classes of the packings (paper Fig. 6)\n\nInscribed throat radius of the initial "
        "pore network of each stage's re-simulation; the paper's classes: P1 inter-aggregate, P2 inside the 1 mm "
        "aggregates, P3 inside the 0.4 mm ones, P4 inside the coating.\n\n| class |";
  for (const auto& n : names) md << " " << n << " |";
  md << "\n|---|";
  for (std::size_t k = 0; k < names.size(); ++k) md << "---|";
  md << "\n";
  std::ostringstream dat;
  dat << "# class";
  for (const auto& n : names) dat << " " << n << "_fraction";
  dat << "\n";
  for (int q = 0; q < 4; ++q) {
    md << "| " << kClass[q] << " |";
    dat << "P" << q + 1;
    for (const auto& c : counts) {
      std::int64_t total = 0;
      for (std::int64_t v : c) total += v;
      const double f = total > 0 ? static_cast<double>(c[static_cast<std::size_t>(q)]) / static_cast<double>(total) : 0.0;
      md << " " << c[static_cast<std::size_t>(q)] << " (" << sig(100.0 * f) << " %) |";
      dat << " " << text::num(f);
    }
    md << "\n";
    dat << "\n";
  }
  std::filesystem::create_directories(fig_dir);
  write_text_atomic(fig_dir / "fig6.dat", dat.str());
  std::ostringstream gp;
  gp << "set terminal pngcairo size 800,500\nset output 'fig6.png'\nset style data histograms\n"
     << "set style histogram clustered gap 1\nset style fill solid 0.8 border -1\nset logscale y\nset yrange [1e-5:1]\n"
     << "set ylabel 'fraction of throats [-]'\nset grid ytics\nset title 'throat-size classes (paper Fig. 6)'\nplot ";
  for (std::size_t k = 0; k < names.size(); ++k)
    gp << (k ? ", " : "") << "'fig6.dat' using " << k + 2 << (k == 0 ? ":xtic(1)" : "") << " title '" << names[k] << "'";
  gp << "\n";
  write_text_atomic(fig_dir / "fig6.gp", gp.str());
  render(md, fig_dir, "fig6.gp", "fig6.png", "throat-size classes (Fig. 6)", gnuplot);
}

}  // namespace drilos::pipeline::evidence
