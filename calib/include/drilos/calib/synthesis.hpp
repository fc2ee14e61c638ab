#pragma once
// Deterministic generator of a SYNTHETIC drainage experiment (for examples and tests; not
// measured data). Per treatment, n samples with macro parameters drawn around a table's
// means with sd = se * sqrt(n), then the laser and tensiometer records a sand-box run of
// each would give (seed §2.5): suction held at 0, lowered at a constant rate, laser at
// 10 Hz quantised to 0.003 mm with sensor noise, tensiometer at 0.2 Hz on its own clock.
//
// Per-sample parameters. a, b, c are log-normal (always positive); a and c come from one
// normal variate (correlation corr_a_c on the normal scale; 1 = comonotone: a sample that
// compresses more before crushing carries more strain after it), b independently. The n
// draws of each parameter are then transformed (power, then scale) so that their sample
// mean and sample sd (n - 1) equal the target exactly: the reduction back to the table
// then measures the processing chain, not the luck of n draws. Each curve is continuous:
// x* = c / (a - b) (the draw is rejected if x* falls outside the ramp's usable range).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "drilos/calib/empirical.hpp"

namespace drilos::calib {

struct SynthesisSettings {
  std::uint64_t seed = 20231;          // every random choice derives from it
  int n_samples = 40;                  // per treatment
  double corr_a_c = 1.0;               // correlation of a and c on the normal scale [-]
  // Sand box and sensors
  double hold_s = 8.0;                 // [s] suction held at 0 before the ramp
  double ramp_rate_Pa_per_s = 50.0;    // [Pa/s] suction increase
  double max_suction_Pa = 9000.0;      // [Pa] end of the ramp (record ends there)
  double laser_rate_Hz = 10.0;         // [Hz]
  double laser_resolution_mm = 0.003;  // [mm] quantisation of the laser height
  double laser_noise_mm = 0.002;       // [mm] sd of the sensor noise before quantisation
  double laser_zero_mm = 2.0;          // [mm] laser reading of the surface at the start
  double tensiometer_period_s = 5.0;   // [s] 0.2 Hz
  double tensiometer_noise_Pa = 5.0;   // [Pa] sd
  double tensiometer_resolution_Pa = 1.0;  // [Pa] rounding of the readings
  double clock_offset_s = 2.7;         // [s] tensiometer clock behind the laser clock
  double initial_height_mm = 10.0;     // [mm] mean sample height (cubes of ~10 mm)
  double initial_height_sd_mm = 0.3;   // [mm]
  double min_segment_Pa = 500.0;       // [Pa] x* must lie in [this, max_suction - this]
  int max_attempts = 100;              // redraws (new streams) if a draw violates that
};

// The drawn per-sample truth, written to truth.csv beside the manifest.
struct SyntheticSample {
  std::string sample, treatment;
  double a, b, c, x_star;          // [1/Pa], [1/Pa], [-], [Pa]
  double initial_height_mm;        // [mm]
};

// Draws the samples of one treatment (target: mean and se of a, b, c of `target`).
std::vector<SyntheticSample> draw_samples(const MacroParameters& target,
                                          const SynthesisSettings& settings, std::uint64_t stream);

// Writes `dir`/manifest.csv, truth.csv and per sample laser/<s>.csv, tensiometer/<s>.csv for
// each target treatment. All files carry a "# SYNTHETIC" comment with the seed. Returns the
// truth. Existing files are overwritten (each written atomically).
std::vector<SyntheticSample> synthesize_experiment(const std::filesystem::path& dir,
                                                   const std::vector<MacroParameters>& targets,
                                                   const SynthesisSettings& settings);

}  // namespace drilos::calib

namespace drilos::calib {
// Reads truth.csv back (sample,treatment,a_per_Pa,b_per_Pa,c,x_star_Pa,initial_height_mm).
std::vector<SyntheticSample> read_truth_csv(const std::filesystem::path& path);
}  // namespace drilos::calib
