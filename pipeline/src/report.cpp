// The report: tables of what the stages wrote, next to the paper's values (seed §3.2,
// Table 2, Fig. 7). Formatting only.
#include "drilos/pipeline/report.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <ostream>
#include <sstream>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"
#include "drilos/calib/empirical.hpp"
#include "drilos/core/packing.hpp"
#include "drilos/ml/train.hpp"
#include "drilos/pipeline/stages.hpp"
#include "drilos/pipeline/sweep.hpp"
#include "report_evidence.hpp"
#include "text_out.hpp"

namespace drilos::pipeline {

using text::jnum;
using text::quote;
using text::sig;

namespace {

// Paper §3.2: calibrated micro parameters (value, cv) and Fig. 7's dominant importances.
struct PaperStage {
  const char* name;
  const char* treatment;
  double young_Pa, young_cv, bond_Pa, bond_cv;
  const char* dominant;                 // the micro parameter the paper found dominant
  std::array<double, 3> importance;     // its importance for a, b, c
};
constexpr PaperStage kPaper[2] = {
    {"matrix", "matrix", 6.7e6, 0.0802, 870.0, 0.0865, "bond_strength", {0.98, 0.96, 0.98}},
    {"coated", "coated", 13.6e6, 0.1607, 500e6, 0.0829, "young", {0.97, 0.84, 0.94}},
};

std::string pct(double v) { return sig(100.0 * v, 3) + " %"; }

}  // namespace

std::filesystem::path find_gnuplot() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return {};
  std::string p = path;
  std::size_t start = 0;
  while (start <= p.size()) {
    const std::size_t end = p.find(':', start);
    const std::string d = p.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!d.empty()) {
      const auto f = std::filesystem::path(d) / "gnuplot";
      std::error_code ec;
      if (std::filesystem::is_regular_file(f, ec)) return f;
    }
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return {};
}

void write_report(const std::filesystem::path& dir, const ReportOptions& opt, std::ostream& log) {
  // Empirical and the paper's own re-simulation (Table 2)
  const std::filesystem::path emp_file =
      opt.empirical.empty() ? core::data_dir() / "empirical_table2.csv" : std::filesystem::path(opt.empirical);
  const auto rows = calib::read_empirical_csv(emp_file);
  const std::filesystem::path table2 = core::data_dir() / "empirical_table2.csv";
  const auto paper_rows = calib::read_empirical_csv(table2);

  std::ostringstream md, js;
  md << "# drilos report\n\nOutput folder: `" << dir.string() << "`. Empirical values: `" << emp_file.string()
     << "`. Paper values: seed paper §3.2, Table 2, Fig. 7.\n";
  js << "{\n  \"folder\": " << quote(dir.string()) << ",\n  \"empirical_file\": " << quote(emp_file.string())
     << ",\n  \"stages\": {";
  const auto gnuplot = opt.figures ? find_gnuplot() : std::filesystem::path{};
  int n_stages = 0;
  int n_within = 0, n_resim_stages = 0;  // re-simulated values within the empirical se (of 3 per stage)
  for (const auto& paper : kPaper) {
    const auto sdir = dir / paper.name;
    if (!std::filesystem::exists(sdir / "calibration.toml")) continue;
    const auto train = ml::read_train_report(sdir / "train.toml");
    const auto cal = read_calibration(sdir / "calibration.toml");
    const bool have_resim = std::filesystem::exists(sdir / "resim.toml");
    ResimulationSet resims;
    if (have_resim) resims = read_resimulation(sdir / "resim.toml");
    const ResimulationOutcome& re = resims.mean();
    const auto records = read_sweep_records(sdir / "sweep" / "sweep.h5");
    const calib::MacroParameters& emp = calib::find_row(rows, opt.empirical_source, cal.treatment, emp_file.string());
    const calib::MacroParameters* paper_sim = nullptr;
    for (const auto& r : paper_rows)
      if (r.source == "simulation" && r.treatment == paper.treatment) paper_sim = &r;

    // Sweep summary: failures with reasons, crack counts
    std::int64_t n_ok = 0;
    std::ostringstream fails;
    double cr_sum[4] = {0, 0, 0, 0}, cr_max[4] = {0, 0, 0, 0};
    for (const auto& r : records) {
      if (r.status == RunStatus::ok) ++n_ok;
      else fails << "- draw " << r.index << " (" << to_string(r.status) << "): " << r.reason.substr(0, 300) << "\n";
      for (int k = 0; k < 4; ++k) cr_sum[k] += double(r.cracks[k]), cr_max[k] = std::max(cr_max[k], double(r.cracks[k]));
    }
    const double n_rec = std::max<double>(1.0, double(records.size()));

    md << "\n## Stage " << (n_stages + 1) << ": " << paper.name << "\n\n";
    md << "Sweep: " << records.size() << " simulations, " << n_ok << " usable, " << records.size() - n_ok
       << " failed (excluded from training).\n";
    if (!fails.str().empty()) md << "\n" << fails.str();
    evidence::model(md, sdir / "resim" / "run.h5");
    evidence::range_finding(md, sdir / "ranges" / "ranges.toml");
    const std::array<bool, 3> in_sweep = evidence::response(md, records, emp, train.input_names);
    // Calibrated micro parameters
    md << "\n### Calibrated micro parameters\n\n"
       << "| parameter | at mean | at mean + se | at mean − se | mean | cv | paper | paper cv |\n"
       << "|---|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < cal.parameters.size(); ++i) {
      const auto& p = cal.parameters[i];
      const bool young = i == 0;
      md << "| " << p.name << " | " << sig(p.values[0], 4) << " | " << sig(p.values[1], 4) << " | "
         << sig(p.values[2], 4) << " | " << sig(p.mean, 4) << " | " << pct(p.cv) << " | "
         << sig(young ? paper.young_Pa : paper.bond_Pa, 3) << " | " << pct(young ? paper.young_cv : paper.bond_cv) << " |\n";
    }
    md << "\nObjective (Eq. 8) at the optimum: mean " << pct(cal.objective[0]) << ", +se " << pct(cal.objective[1])
       << ", −se " << pct(cal.objective[2]) << " (paper: " << (n_stages == 0 ? "0.4" : "0.3") << " %).\n";
    // Macro parameters
    md << "\n### Macro parameters (strain–pressure curve)\n\n| | a [1/Pa] | b [1/Pa] | c [-] | x* [Pa] |\n|---|---|---|---|---|\n"
       << "| empirical (mean ± se) | " << sig(emp.a) << " ± " << sig(emp.se_a) << " | " << sig(emp.b) << " ± "
       << sig(emp.se_b) << " | " << sig(emp.c) << " ± " << sig(emp.se_c) << " | " << sig(emp.x_star) << " |\n"
       << "| forest at the calibrated point | " << sig(cal.predicted[0][0]) << " | " << sig(cal.predicted[0][1])
       << " | " << sig(cal.predicted[0][2]) << " | |\n";
    std::array<bool, 3> within{};
    if (have_resim) {
      const char* kLabel[3] = {"mean", "mean + se", "mean − se"};
      for (std::size_t k = 0; k < (resims.has_se ? 3u : 1u); ++k) {
        const auto& r = resims.runs[k];
        md << "| drilos re-simulation at the " << kLabel[k] << " parameters | " << sig(r.a) << " | " << sig(r.b) << " | "
           << sig(r.c) << " | " << sig(r.x_star) << " |\n";
      }
      md << "| re-simulation (mean) / empirical | " << sig(re.a / emp.a) << " | " << sig(re.b / emp.b) << " | "
         << sig(re.c / emp.c) << " | |\n";
      // Table 2's test: the re-simulated value within the empirical mean ± se
      const std::array<double, 3> got = {re.a, re.b, re.c}, want = {emp.a, emp.b, emp.c}, se = {emp.se_a, emp.se_b, emp.se_c};
      md << "| within mean ± se? |";
      for (std::size_t q = 0; q < 3; ++q) {
        const bool in = std::abs(got[q] - want[q]) <= se[q];
        n_within += in ? 1 : 0;
        within[q] = in;
        md << " " << (in ? "yes" : "no") << " (" << sig((got[q] - want[q]) / se[q], 3) << " se) |";
      }
      md << " |\n";
      ++n_resim_stages;
    }
    if (paper_sim)
      md << "| paper re-simulation | " << sig(paper_sim->a) << " | " << sig(paper_sim->b) << " | " << sig(paper_sim->c)
         << " | |\n";
    if (have_resim)
      evidence::misses(md, {re.a, re.b, re.c}, {cal.predicted[0][0], cal.predicted[0][1], cal.predicted[0][2]}, emp,
                       in_sweep, cal.objective[0]);
    // Forest
    md << "\n### Random forest (one per output; " << train.n_train << " train / " << train.n_test << " test)\n\n"
       << "| output | R² test | R² OOB |";
    for (const auto& n : train.input_names) md << " MDI " << n << " |";
    for (const auto& n : train.input_names) md << " perm. " << n << " |";
    md << " paper importance of " << paper.dominant << " |\n|---|---|---|";
    for (std::size_t i = 0; i < 2 * train.input_names.size() + 1; ++i) md << "---|";
    md << "\n";
    const std::size_t dom = std::string(paper.dominant) == "young" ? 0 : 1;
    // Per output o: R² on the test part, OOB R², and per input MDI and permutation importance
    constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
    const auto n_in = static_cast<int>(train.input_names.size());
    const auto r2_test = [&](int o) { return train.test_r2 ? (*train.test_r2)(o) : kNone; };
    const auto column = [&](const Eigen::MatrixXd& m, int o) {
      std::vector<double> v;
      for (int i = 0; i < n_in; ++i) v.push_back(m(i, o));
      return v;
    };
    const auto mdi = [&](int o) { return column(train.mdi, o); };
    const auto perm = [&](int o) {
      return train.permutation ? column(train.permutation->mean, o) : std::vector<double>(n_in, kNone);
    };
    for (std::size_t o = 0; o < train.output_names.size(); ++o) {
      const int q = static_cast<int>(o);
      md << "| " << train.output_names[o] << " | " << sig(r2_test(q)) << " | " << sig(train.oob_r2(q)) << " |";
      for (double v : mdi(q)) md << " " << sig(v) << " |";
      for (double v : perm(q)) md << " " << sig(v) << " |";
      md << " " << (o < 3 ? sig(paper.importance[o]) : "") << " |\n";
    }
    (void)dom;
    // Cracks
    md << "\n### Cracks (cumulative at the end of drainage)\n\n| | tensile matrix | tensile coating | shear matrix | shear coating | area [m²] |\n|---|---|---|---|---|---|\n"
       << "| sweep mean | " << sig(cr_sum[0] / n_rec) << " | " << sig(cr_sum[1] / n_rec) << " | " << sig(cr_sum[2] / n_rec)
       << " | " << sig(cr_sum[3] / n_rec) << " | |\n| sweep max | " << sig(cr_max[0]) << " | " << sig(cr_max[1]) << " | "
       << sig(cr_max[2]) << " | " << sig(cr_max[3]) << " | |\n";
    if (have_resim)
      md << "| re-simulation | " << re.cracks[0] << " | " << re.cracks[1] << " | " << re.cracks[2] << " | " << re.cracks[3]
         << " | " << sig(re.crack_area) << " |\n";

    // Figure data: sweep curves, re-simulation, empirical bilinear fit
    if (opt.figures) {
      const auto fdir = dir / "figures";
      std::filesystem::create_directories(fdir);
      std::ostringstream dat, gp;
      dat << "# sweep curves: pc [Pa], true strain [-]; one block per simulation\n";
      for (const auto& r : records) {
        for (std::size_t k = 0; k < r.pc.size(); ++k) dat << r.pc[k] << " " << r.strain[k] << "\n";
        dat << "\n\n";
      }
      write_text_atomic(fdir / (std::string(paper.name) + "_sweep.dat"), dat.str());
      std::ostringstream rd;
      rd << "# re-simulation: pc [Pa], true strain [-], empirical bilinear fit [-]\n";
      const double xs = emp.a != emp.b ? emp.c / (emp.a - emp.b) : 0.0;
      for (std::size_t k = 0; k < re.pc.size(); ++k) {
        const double x = re.pc[k];
        rd << x << " " << re.strain[k] << " " << (x < xs ? emp.a * x : emp.b * x + emp.c) << "\n";
      }
      write_text_atomic(fdir / (std::string(paper.name) + "_resim.dat"), rd.str());
      gp << "set terminal pngcairo size 900,600\nset output '" << paper.name << "_curves.png'\n"
         << "set xlabel 'pressure head [Pa]'\nset ylabel 'true strain [-]'\nset key top left\n"
         << "plot '" << paper.name << "_sweep.dat' with lines lc rgb '#bbbbbb' title 'sweep', '" << paper.name
         << "_resim.dat' using 1:2 with linespoints lw 2 title 're-simulation', '' using 1:3 with lines lw 2 dt 2 title 'empirical bilinear fit'\n";
      write_text_atomic(fdir / (std::string(paper.name) + "_curves.gp"), gp.str());
      evidence::render(md, fdir, std::string(paper.name) + "_curves.gp", std::string(paper.name) + "_curves.png",
                       "strain–pressure curves", gnuplot);
      evidence::ForestScores scores{train.input_names, train.output_names, {}, {}, {}};
      for (std::size_t o = 0; o < train.output_names.size(); ++o) {
        const int q = static_cast<int>(o);
        scores.r2_test.push_back(r2_test(q));
        scores.r2_oob.push_back(train.oob_r2(q));
        scores.mdi.push_back(mdi(q));
      }
      std::array<std::filesystem::path, 3> curves;
      for (std::size_t k = 0; k < 3; ++k) curves[k] = sdir / kResimDirs[k] / "curve.csv";
      evidence::figures(md, fdir, paper.name, scores, curves, emp, gnuplot);
    }

    // JSON
    js << (n_stages ? "," : "") << "\n    " << quote(paper.name) << ": {\n      \"n_simulations\": " << records.size()
       << ", \"n_ok\": " << n_ok << ",\n      \"calibrated\": {";
    for (std::size_t i = 0; i < cal.parameters.size(); ++i) {
      const auto& p = cal.parameters[i];
      js << (i ? ", " : "") << quote(p.name) << ": {\"at_mean\": " << jnum(p.values[0]) << ", \"at_plus_se\": "
         << jnum(p.values[1]) << ", \"at_minus_se\": " << jnum(p.values[2]) << ", \"mean\": " << jnum(p.mean)
         << ", \"cv\": " << jnum(p.cv) << ", \"paper\": " << jnum(i == 0 ? paper.young_Pa : paper.bond_Pa)
         << ", \"paper_cv\": " << jnum(i == 0 ? paper.young_cv : paper.bond_cv) << "}";
    }
    js << "},\n      \"objective\": " << text::list({cal.objective.begin(), cal.objective.end()}, true)
       << ",\n      \"empirical\": {\"a\": " << jnum(emp.a) << ", \"b\": " << jnum(emp.b) << ", \"c\": " << jnum(emp.c)
       << "},\n      \"resimulated\": ";
    if (have_resim) {
      const auto run_json = [&](const ResimulationOutcome& r) {
        js << "{\"a\": " << jnum(r.a) << ", \"b\": " << jnum(r.b) << ", \"c\": " << jnum(r.c) << ", \"x_star\": "
           << jnum(r.x_star) << ", \"cracks\": [" << r.cracks[0] << ", " << r.cracks[1] << ", " << r.cracks[2] << ", "
           << r.cracks[3] << "], \"crack_area_m2\": " << jnum(r.crack_area);
      };
      run_json(re);
      js << ", \"within_se\": [" << (within[0] ? "true" : "false") << ", " << (within[1] ? "true" : "false") << ", "
         << (within[2] ? "true" : "false") << "]";
      if (resims.has_se)
        for (std::size_t k = 1; k < 3; ++k) {
          js << ", " << quote(kResimRuns[k]) << ": ";
          run_json(resims.runs[k]);
          js << "}";
        }
      js << "}";
    } else js << "null";
    js << ",\n      \"forest\": {";
    for (std::size_t o = 0; o < train.output_names.size(); ++o) {
      const int q = static_cast<int>(o);
      js << (o ? ", " : "") << quote(train.output_names[o]) << ": {\"r2_test\": " << jnum(r2_test(q))
         << ", \"r2_oob\": " << jnum(train.oob_r2(q)) << ", \"mdi\": " << text::list(mdi(q), true)
         << ", \"permutation\": " << text::list(perm(q), true) << "}";
    }
    js << "},\n      \"inputs\": [";
    for (std::size_t i = 0; i < train.input_names.size(); ++i) js << (i ? ", " : "") << quote(train.input_names[i]);
    js << "]\n    }";
    ++n_stages;
  }
  if (n_stages == 0)
    fail((dir / "matrix" / "calibration.toml").string(), "report", "no finished stage", "a pipeline output folder");
  if (n_resim_stages > 0)
    md << "\n**Re-simulated values within the empirical mean ± se: " << n_within << " of " << 3 * n_resim_stages
       << "** (paper: 4 of 6 by Table 2).\n";
  if (opt.figures) {
    evidence::throat_classes(md, dir / "figures", {kPaper[0].name, kPaper[1].name},
                             {dir / kPaper[0].name / kResimDirs[0] / "run.h5", dir / kPaper[1].name / kResimDirs[0] / "run.h5"},
                             gnuplot);
    evidence::pore_structure(md, dir / "figures", {kPaper[0].name, kPaper[1].name},
                             {dir / kPaper[0].name / kResimDirs[0] / "curve.csv", dir / kPaper[1].name / kResimDirs[0] / "curve.csv"},
                             gnuplot);
  }
  if (opt.figures && gnuplot.empty()) {
    md << "\nFigures: gnuplot is not installed; the data and scripts are in `figures/` (run `gnuplot *.gp` there).\n";
    log << "  report: gnuplot not found on PATH, figures skipped (data and scripts in " << (dir / "figures").string() << ")\n";
  }
  js << "\n  }\n}\n";
  write_text_atomic(dir / "report.json", js.str());
  write_text_atomic(dir / "report.md", md.str());
}

}  // namespace drilos::pipeline
