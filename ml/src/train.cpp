// Training stage: split, fit, score, report.
#include "drilos/ml/train.hpp"

#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "drilos/base/error.hpp"
#include "drilos/version.hpp"

namespace drilos::ml {
namespace {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += std::string("\\") + c;
    else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else out += c;
  }
  return out + "\"";
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

TrainResult train(const Dataset& data, const Dataset* test, const TrainOptions& options) {
  if (options.permutation_repeats < 1)
    fail("train options", "permutation repeats", std::to_string(options.permutation_repeats), ">= 1");
  if (!(options.test_fraction >= 0.0 && options.test_fraction < 1.0))
    fail("train options", "test fraction", std::to_string(options.test_fraction), "in [0, 1)");
  if (data.n_samples() == 0) fail(data.source, "", "0 samples (empty training set)", ">= 1 sample");

  // Train and test parts
  Dataset train_part, test_part;
  bool has_test = true;
  if (test) {
    if (test->input_names != data.input_names || test->output_names != data.output_names)
      fail(test->source, "columns", "different inputs or outputs", "the training file's columns");
    train_part = data;
    test_part = *test;
  } else if (options.test_fraction > 0.0) {
    const auto split = train_test_split(data.n_samples(), options.test_fraction, options.split_seed);
    train_part = subset(data, split.train);
    test_part = subset(data, split.test);
  } else {
    train_part = data;
    has_test = false;
  }

  TrainReport r;
  r.source = data.source;
  r.test_source = test ? test->source : "";
  r.options = options;
  r.input_names = data.input_names;
  r.output_names = data.output_names;
  r.n_train = train_part.n_samples();
  r.n_test = has_test ? test_part.n_samples() : 0;
  r.threads = options.forest.n_threads > 0 ? options.forest.n_threads : omp_get_max_threads();

  // Fit (timed)
  const auto t0 = std::chrono::steady_clock::now();
  Forest forest = Forest::fit(train_part.X, train_part.Y, options.forest, data.input_names, data.output_names);
  r.fit_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.oob_r2 = forest.oob_r2();
  r.mdi = forest.mdi_importance();

  // Held-out scores
  if (has_test) {
    r.test_r2 = r2_score(test_part.Y, forest.predict(test_part.X));
    if (test_part.n_samples() >= 2)
      r.permutation = permutation_importance(forest, test_part.X, test_part.Y, options.permutation_repeats,
                                             options.permutation_seed);
  }
  return TrainResult{std::move(forest), std::move(r)};
}

std::string report_text(const TrainReport& r) {
  std::ostringstream o;
  char buf[256];
  o << "training data: " << r.source << " (" << r.n_train << " training samples";
  if (r.test_source.empty() && r.n_test > 0) o << ", " << r.n_test << " held out at random";
  o << ")\n";
  if (!r.test_source.empty()) o << "test data: " << r.test_source << " (" << r.n_test << " samples)\n";
  const ForestSettings& s = r.options.forest;
  std::snprintf(buf, sizeof buf, "forest: %s, %d trees, max depth %d, seed %llu, %d threads; fit %.3f s\n",
                to_string(s.mode), s.n_trees, s.max_depth, static_cast<unsigned long long>(s.seed), r.threads,
                r.fit_seconds);
  o << buf;
  for (std::size_t j = 0; j < r.output_names.size(); ++j) {
    const int q = static_cast<int>(j);
    o << "output " << r.output_names[j] << ":";
    if (r.test_r2) {
      std::snprintf(buf, sizeof buf, " test R2 %.4f,", (*r.test_r2)(q));
      o << buf;
    }
    std::snprintf(buf, sizeof buf, " OOB R2 %.4f\n", r.oob_r2(q));
    o << buf;
    for (std::size_t i = 0; i < r.input_names.size(); ++i) {
      const int p = static_cast<int>(i);
      std::snprintf(buf, sizeof buf, "  %-20s MDI %.4f", r.input_names[i].c_str(), r.mdi(p, q));
      o << buf;
      if (r.permutation) {
        std::snprintf(buf, sizeof buf, "  permutation %.4f +- %.4f", r.permutation->mean(p, q),
                      r.permutation->sd(p, q));
        o << buf;
      }
      o << "\n";
    }
  }
  return o.str();
}

std::string report_json(const TrainReport& r) {
  std::ostringstream o;
  const ForestSettings& s = r.options.forest;
  const auto names = [](const std::vector<std::string>& v) {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + json_string(v[i]);
    return out + "]";
  };
  const auto per_output = [&](const Eigen::VectorXd& v) {
    std::string out = "{";
    for (std::size_t j = 0; j < r.output_names.size(); ++j)
      out += (j ? ", " : "") + json_string(r.output_names[j]) + ": " + json_number(v(static_cast<int>(j)));
    return out + "}";
  };
  const auto per_output_input = [&](const Eigen::MatrixXd& m) {
    std::string out = "{";
    for (std::size_t j = 0; j < r.output_names.size(); ++j) {
      out += (j ? ", " : "") + json_string(r.output_names[j]) + ": {";
      for (std::size_t i = 0; i < r.input_names.size(); ++i)
        out += (i ? ", " : "") + json_string(r.input_names[i]) + ": " +
               json_number(m(static_cast<int>(i), static_cast<int>(j)));
      out += "}";
    }
    return out + "}";
  };
  o << "{\n";
  o << "  \"tool\": \"drilos-train\",\n";
  o << "  \"drilos_version\": " << json_string(kVersion) << ",\n";
  o << "  \"training_data\": " << json_string(r.source) << ",\n";
  o << "  \"test_data\": " << (r.test_source.empty() ? "null" : json_string(r.test_source)) << ",\n";
  o << "  \"inputs\": " << names(r.input_names) << ",\n";
  o << "  \"outputs\": " << names(r.output_names) << ",\n";
  o << "  \"settings\": {\"mode\": " << json_string(to_string(s.mode)) << ", \"n_trees\": " << s.n_trees
    << ", \"max_depth\": " << s.max_depth << ", \"min_samples_split\": " << s.min_samples_split
    << ", \"min_samples_leaf\": " << s.min_samples_leaf << ", \"max_features\": " << s.max_features
    << ", \"bootstrap\": " << (s.bootstrap ? "true" : "false") << ", \"seed\": " << s.seed
    << ", \"threads\": " << r.threads << "},\n";
  o << "  \"split\": {\"test_fraction\": " << json_number(r.test_source.empty() ? r.options.test_fraction : 0.0)
    << ", \"split_seed\": " << r.options.split_seed << ", \"n_train\": " << r.n_train
    << ", \"n_test\": " << r.n_test << "},\n";
  o << "  \"fit_seconds\": " << json_number(r.fit_seconds) << ",\n";
  o << "  \"test_r2\": " << (r.test_r2 ? per_output(*r.test_r2) : std::string("null")) << ",\n";
  o << "  \"oob_r2\": " << per_output(r.oob_r2) << ",\n";
  o << "  \"importance_mdi\": " << per_output_input(r.mdi) << ",\n";
  o << "  \"importance_permutation\": "
    << (r.permutation ? "{\"repeats\": " + std::to_string(r.options.permutation_repeats) +
                            ", \"seed\": " + std::to_string(r.options.permutation_seed) +
                            ", \"mean\": " + per_output_input(r.permutation->mean) +
                            ", \"sd\": " + per_output_input(r.permutation->sd) + "}"
                      : std::string("null"))
    << "\n";
  o << "}\n";
  return o.str();
}

}  // namespace drilos::ml
