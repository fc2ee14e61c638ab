#pragma once
// Drainage-experiment processing (seed §2.5, docs/physics.md §7): laser heights (10 Hz) and
// tensiometer pressure heads (0.2 Hz) of each sample -> true strain against pressure head
// -> two-segment fit per sample -> mean and standard error per treatment.
//
// File formats (CSV, header line required, '#' lines are comments):
//   laser        time_s, then either one column height_mm (one surface height per scan) or
//                several columns (any names, e.g. z000_mm..z639_mm) holding one profile per
//                scan [mm]; empty profile fields are missing points; the scan's height is
//                the mean of its points. Height of the sample surface, increasing upwards.
//   tensiometer  time_s, pressure_head_Pa: suction [Pa], positive when drying (the paper's
//                x axis). Other columns are ignored.
//   manifest     sample,treatment,laser,tensiometer,initial_height_mm[,clock_offset_s]
//                [,t_start_s][,t_end_s]; file paths relative to the manifest's folder;
//                initial_height_mm = sample height h0 [mm]; clock_offset_s: the tensiometer
//                clock reads t_T when the laser clock reads t_T + clock_offset_s (empty or
//                absent: ProcessingSettings::clock_offset_s); t_start_s, t_end_s: analysis
//                window on the laser clock (empty = whole overlap).
#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "drilos/calib/empirical.hpp"
#include "drilos/calib/two_segment.hpp"

namespace drilos::calib {

struct LaserSeries {
  std::vector<double> time;    // [s] laser clock, strictly increasing
  std::vector<double> height;  // [mm] surface height per scan (profile mean)
  std::string source;
};

struct TensiometerSeries {
  std::vector<double> time;           // [s] tensiometer clock, strictly increasing
  std::vector<double> pressure_head;  // [Pa] suction, positive when drying
  std::string source;
};

LaserSeries read_laser_csv(const std::filesystem::path& path);
TensiometerSeries read_tensiometer_csv(const std::filesystem::path& path);

// The two clocks on the laser time axis: the scans inside the overlap of both records
// (and inside [t_start, t_end]), with the pressure head interpolated linearly to the scan
// times. Tensiometer time t_T maps to t_T + clock_offset_s on the laser clock.
struct AlignedSeries {
  std::vector<double> time;           // [s] laser clock
  std::vector<double> pressure_head;  // [Pa]
  std::vector<double> height;         // [mm]
};
AlignedSeries align_clocks(const LaserSeries& laser, const TensiometerSeries& tensiometer,
                           double clock_offset_s,
                           double t_start = -std::numeric_limits<double>::infinity(),
                           double t_end = std::numeric_limits<double>::infinity());

// True strain of Eq. 7, compression positive: e = Δh / h0 (Δh = h - h_ref, negative on
// shrinkage), ε = -ln(1 + e) = ln(h0 / (h0 + Δh)), so shrinkage gives ε > 0 as in the
// paper's curves. Throws unless h0 > 0 and 1 + e > 0.
double true_strain(double height_change_mm, double initial_height_mm);

// Centred moving average over `window` consecutive values (odd, >= 1), "valid" part only:
// out[j] = mean(v[j .. j + window - 1]), n - window + 1 values, centred on v[j + window/2].
std::vector<double> moving_average(std::span<const double> v, int window);

struct ProcessingSettings {
  double clock_offset_s = 0.0;       // [s] default tensiometer-to-laser clock offset
  int moving_average_window = 11;    // [scans] odd; 11 scans = 1.1 s at 10 Hz
  double reference_window_s = 2.0;   // [s] h_ref = mean height over the first scans (at rest)
  double pressure_scale = 1.0;       // factor on the tensiometer column: -1 when it reads
                                     // negative under suction, -100 for hPa of pressure
  TwoSegmentSettings fit{};          // breakpoint search settings
};

// One sample's processed curve and fit.
struct SampleResult {
  std::string sample;
  std::string treatment;
  std::vector<double> pressure_head;  // [Pa] at the smoothed points
  std::vector<double> strain;         // [-] smoothed true strain
  double reference_height_mm = 0;     // [mm] laser height h_ref at the start
  TwoSegmentFit fit;
};

struct ManifestEntry {
  std::string sample;
  std::string treatment;
  std::filesystem::path laser;        // absolute or relative to the working directory
  std::filesystem::path tensiometer;
  double initial_height_mm = 0;       // [mm] h0
  double clock_offset_s = std::numeric_limits<double>::quiet_NaN();  // NaN = default
  double t_start_s = -std::numeric_limits<double>::infinity();
  double t_end_s = std::numeric_limits<double>::infinity();
};
std::vector<ManifestEntry> read_manifest(const std::filesystem::path& path);

// Processes one sample: align, strain, smooth, fit.
SampleResult process_sample(const ManifestEntry& entry, const LaserSeries& laser,
                            const TensiometerSeries& tensiometer, const ProcessingSettings& settings);
SampleResult process_sample(const ManifestEntry& entry, const ProcessingSettings& settings);

// Mean and standard error (sample sd / sqrt(n)) of a, b, c, x* per treatment, in order of
// first appearance; source = `source`.
std::vector<MacroParameters> summarize(const std::vector<SampleResult>& samples,
                                       const std::string& source);
// Per-sample table: sample,treatment,n_points,a_per_Pa,a_se_per_Pa,...,rss,r2.
void write_samples_csv(const std::filesystem::path& path, const std::vector<SampleResult>& samples);

}  // namespace drilos::calib

namespace drilos::calib {
// One sample's smoothed curve and its fit: pressure_head_Pa,strain,fit (for plots).
void write_curve_csv(const std::filesystem::path& path, const SampleResult& sample);
}  // namespace drilos::calib
