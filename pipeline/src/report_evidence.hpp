#pragma once
// The report's evidence sections (issue "close the calibration loop", docs/pipe.md § report):
// the range finding's verdict, the sweep's response against the targets with the count of
// capped (unconverged) pressure steps, and the paper's Fig. 7 (R² and importances as bars)
// and Figs. 8–9 (strain, mean particle speed and new cracks per pressure step of the
// re-simulation, with the empirical bilinear curve and its se envelope) as data files and
// gnuplot scripts, rendered when gnuplot is found. Formatting only: every number comes from
// a file a stage wrote.
#include <array>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "drilos/calib/empirical.hpp"
#include "drilos/pipeline/sweep.hpp"

namespace drilos::pipeline::evidence {

// Runs gnuplot on `script` in `dir` (nothing when `gnuplot` is empty) and adds the image line
// of `png` (relative to the report: figures/<png>) to `md`, or a line saying that it failed.
void render(std::ostream& md, const std::filesystem::path& dir, const std::string& script, const std::string& png,
            const std::string& caption, const std::filesystem::path& gnuplot);

// The drainage model the stage's simulations ran (from the re-simulation's run.h5 settings):
// reservoir faces, side boundary, strain observable, trapping, textural pores with their
// primaries, bridges, the DEM step cap per pressure step. Nothing when the file is absent.
void model(std::ostream& md, const std::filesystem::path& run_h5);

// A stage's ranges.toml (<stage>/ranges/ranges.toml) as a short section; nothing when the
// file does not exist (no range finding).
void range_finding(std::ostream& md, const std::filesystem::path& ranges_toml);

// Span of the usable draws' a, b, c against the empirical mean ± se (inside / outside), and
// the pressure steps that hit the DEM step cap (draws affected, steps in all). For each
// target outside the span, a line that says on which side, by how many se, which draw came
// nearest (its micro parameters, named by `input_names`) and, for b, how many draws swell
// back after air entry (b < 0) against a measured b > 0; then the capped steps and the draws
// begun again with a smaller time step. Returns, per macro parameter, whether its target ±
// se lies inside the span.
std::array<bool, 3> response(std::ostream& md, const std::vector<SimulationRecord>& records,
                             const calib::MacroParameters& emp, const std::vector<std::string>& input_names = {});

// Why each re-simulated value outside the empirical mean ± se missed, from measurements: out
// of the sweep's reach (`in_sweep` false), or inside it and missed by the forest at the
// optimum (its prediction within se, the re-simulation not), or the Eq. 8 compromise (the
// forest's prediction at the optimum outside se too). Nothing when all three are within.
void misses(std::ostream& md, const std::array<double, 3>& resimulated, const std::array<double, 3>& predicted,
            const calib::MacroParameters& emp, const std::array<bool, 3>& in_sweep, double objective);

// The forest's scores per output, as Fig. 7 shows them.
struct ForestScores {
  std::vector<std::string> inputs, outputs;
  std::vector<double> r2_test, r2_oob;
  std::vector<std::vector<double>> mdi;  // [output][input]
};

// Fig. 7 and Figs. 8–9 of one stage into `fig_dir` (<stage>_fig7.dat/.gp, <stage>_fig89.dat/.gp),
// rendered to PNG when `gnuplot` is not empty; the markdown image lines go to `md`.
// `resim_curves` are the curve.csv of the re-simulations at the mean, mean + se and mean − se
// parameters: Figs. 8–9 are skipped without the first, drawn without the envelope when
// either of the others is absent.
void figures(std::ostream& md, const std::filesystem::path& fig_dir, const std::string& stage,
             const ForestScores& forest, const std::array<std::filesystem::path, 3>& resim_curves,
             const calib::MacroParameters& emp, const std::filesystem::path& gnuplot);

// The paper's Fig. 10: inter-aggregate pore area on the mid-height section [m²] and geometric
// tortuosity [-] against pressure head, for each stage's re-simulation at the mean (its
// curve.csv; stages without one, or whose columns are all NaN, are left out), as a table of
// the first and last values and a two-panel plot (<fig_dir>/fig10.dat/.gp).
void pore_structure(std::ostream& md, const std::filesystem::path& fig_dir, const std::vector<std::string>& stages,
                    const std::vector<std::filesystem::path>& curves, const std::filesystem::path& gnuplot);

// The paper's Fig. 6: the throat-size classes P1–P4 of each stage's packing (the initial
// network of its re-simulation, run.h5 /run/throat_class_count) as a table and a bar chart
// (<fig_dir>/fig6.dat/.gp); stages without a run.h5 are left out.
void throat_classes(std::ostream& md, const std::filesystem::path& fig_dir, const std::vector<std::string>& stages,
                    const std::vector<std::filesystem::path>& run_files, const std::filesystem::path& gnuplot);

}  // namespace drilos::pipeline::evidence
