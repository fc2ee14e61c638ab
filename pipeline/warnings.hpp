#pragma once
// Warnings the mains and the pipeline print about data that trains or inverts badly:
// a constant training output, a calibration bound outside the forest's training range.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "drilos/calib/inversion.hpp"
#include "drilos/ml/dataset.hpp"
#include "drilos/ml/forest.hpp"

namespace drilos::warn {

// One line per output column with a single value in every row: the forest reproduces it
// exactly and its R² and importances mean nothing.
inline std::vector<std::string> constant_outputs(const ml::Dataset& d) {
  std::vector<std::string> out;
  for (int j = 0; j < static_cast<int>(d.Y.cols()); ++j) {
    if (d.Y.rows() == 0 || d.Y.col(j).maxCoeff() != d.Y.col(j).minCoeff()) continue;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", d.Y(0, j));
    out.push_back(d.source + ": output '" + d.output_names[static_cast<std::size_t>(j)] + "' is constant (" + buf +
                  " in all " + std::to_string(d.Y.rows()) +
                  " rows): its forest predicts that value everywhere, and its R² and importances mean nothing");
  }
  return out;
}

// The forest knows its inputs only between its split thresholds (inside the training
// range): outside, every prediction is that of the nearest edge. One line per bound with
// more than half of its width (on its own scale, log or linear) outside that range.
inline std::vector<std::string> bounds_outside_training(const ml::Forest& forest,
                                                        const std::vector<calib::ParameterBound>& bounds) {
  const auto& names = forest.input_names();
  std::vector<double> lo(names.size(), std::numeric_limits<double>::infinity());
  std::vector<double> hi(names.size(), -std::numeric_limits<double>::infinity());
  for (const auto& n : forest.nodes())
    if (n.feature >= 0 && static_cast<std::size_t>(n.feature) < names.size()) {
      lo[static_cast<std::size_t>(n.feature)] = std::min(lo[static_cast<std::size_t>(n.feature)], n.value);
      hi[static_cast<std::size_t>(n.feature)] = std::max(hi[static_cast<std::size_t>(n.feature)], n.value);
    }
  std::vector<std::string> out;
  for (const auto& b : bounds) {
    const auto it = std::find(names.begin(), names.end(), b.name);
    if (it == names.end()) continue;
    const std::size_t i = static_cast<std::size_t>(it - names.begin());
    char buf[400];
    if (!(lo[i] <= hi[i])) {
      std::snprintf(buf, sizeof buf,
                    "bound '%s' = [%.4g, %.4g]: the forest never splits on %s (outside its training data, or not "
                    "an influential input): it cannot resolve it", b.name.c_str(), b.lower, b.upper, b.name.c_str());
      out.push_back(buf);
      continue;
    }
    const bool lg = b.log_scale && b.lower > 0 && lo[i] > 0;
    auto t = [&](double v) { return lg ? std::log(v) : v; };
    const double width = t(b.upper) - t(b.lower);
    const double outside = std::max(0.0, std::min(t(b.upper), t(lo[i])) - t(b.lower)) +
                           std::max(0.0, t(b.upper) - std::max(t(b.lower), t(hi[i])));
    if (width > 0 && outside > 0.5 * width) {
      std::snprintf(buf, sizeof buf,
                    "bound '%s' = [%.4g, %.4g]: %.0f %% of it lies outside the forest's training range (its splits "
                    "span %.4g – %.4g): there the forest is constant, and the inversion cannot resolve %s",
                    b.name.c_str(), b.lower, b.upper, 100 * outside / width, lo[i], hi[i], b.name.c_str());
      out.push_back(buf);
    }
  }
  return out;
}

}  // namespace drilos::warn
