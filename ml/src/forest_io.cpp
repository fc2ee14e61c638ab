// Forest files: HDF5, flat node arrays as stored in memory (layout in docs/formats.md §4.1), so a
// reloaded forest predicts bit-identically.
#include <cmath>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/ml/forest.hpp"
#include "drilos/version.hpp"

namespace drilos::ml {
namespace {
constexpr const char* kFormat = "drilos-forest";
constexpr std::int64_t kFormatVersion = 1;
}  // namespace

void Forest::save(const std::filesystem::path& path) const {
  if (nodes_.empty()) fail(path.string(), "forest", "an untrained forest", "a fitted forest");
  AtomicFile out(path);
  {
    auto f = h5::File::create(out.temp_path());
    // Identification and settings
    f.set_attr("/", "format", kFormat);
    f.set_attr("/", "format_version", kFormatVersion);
    f.set_attr("/", "drilos_version", kVersion);
    f.set_attr("/", "mode", to_string(settings_.mode));
    f.set_attr("/", "n_trees", std::int64_t{settings_.n_trees});
    f.set_attr("/", "max_depth", std::int64_t{settings_.max_depth});
    f.set_attr("/", "min_samples_split", std::int64_t{settings_.min_samples_split});
    f.set_attr("/", "min_samples_leaf", std::int64_t{settings_.min_samples_leaf});
    f.set_attr("/", "max_features", std::int64_t{settings_.max_features});
    f.set_attr("/", "bootstrap", std::int64_t{settings_.bootstrap ? 1 : 0});
    f.set_attr("/", "seed", static_cast<std::int64_t>(settings_.seed));
    f.set_attr("/", "n_training_samples", std::int64_t{n_train_});
    f.set_attr("/", "values_per_leaf", std::int64_t{values_per_leaf_});
    f.write_strings("input_names", input_names_);
    f.write_strings("output_names", output_names_);
    // Trees: structure of arrays over all nodes
    const std::size_t n = nodes_.size();
    std::vector<std::int32_t> feature(n), child(n);
    std::vector<double> value(n);
    for (std::size_t i = 0; i < n; ++i) {
      feature[i] = nodes_[i].feature;
      child[i] = nodes_[i].child;
      value[i] = nodes_[i].value;
    }
    std::vector<std::int64_t> groups(group_tree_begin_.begin(), group_tree_begin_.end());
    f.write("trees/group_tree_begin", groups);
    f.write("trees/tree_node_begin", tree_begin_);
    f.write("trees/node_feature", feature);
    f.write("trees/node_value", value);
    f.write("trees/node_child", child);
    f.write("trees/leaf_values", leaf_values_);
    // Scores from training
    std::vector<double> mdi(static_cast<std::size_t>(n_inputs_) * n_outputs_);
    for (int i = 0; i < n_inputs_; ++i)
      for (int o = 0; o < n_outputs_; ++o) mdi[static_cast<std::size_t>(i) * n_outputs_ + o] = mdi_(i, o);
    f.write("importance/mdi", mdi.data(),
            {static_cast<std::size_t>(n_inputs_), static_cast<std::size_t>(n_outputs_)}, "1");
    std::vector<double> oob(oob_r2_.data(), oob_r2_.data() + oob_r2_.size());
    f.write("score/oob_r2", oob, "1");
    f.close();
  }
  out.commit();
}

Forest Forest::load(const std::filesystem::path& path) {
  const std::string file = path.string();
  auto f = h5::File::open(path);
  if (!f.has_attr("/", "format") || f.attr_string("/", "format") != kFormat)
    fail(file, "attribute 'format'", "missing or different", std::string("'") + kFormat + "'");
  if (f.attr_int("/", "format_version") != kFormatVersion)
    fail(file, "attribute 'format_version'", std::to_string(f.attr_int("/", "format_version")),
         std::to_string(kFormatVersion));
  Forest forest;
  ForestSettings& s = forest.settings_;
  s.mode = multi_output_from_string(f.attr_string("/", "mode"));
  s.n_trees = static_cast<int>(f.attr_int("/", "n_trees"));
  s.max_depth = static_cast<int>(f.attr_int("/", "max_depth"));
  s.min_samples_split = static_cast<int>(f.attr_int("/", "min_samples_split"));
  s.min_samples_leaf = static_cast<int>(f.attr_int("/", "min_samples_leaf"));
  s.max_features = static_cast<int>(f.attr_int("/", "max_features"));
  s.bootstrap = f.attr_int("/", "bootstrap") != 0;
  s.seed = static_cast<std::uint64_t>(f.attr_int("/", "seed"));
  forest.n_train_ = static_cast<int>(f.attr_int("/", "n_training_samples"));
  forest.values_per_leaf_ = static_cast<int>(f.attr_int("/", "values_per_leaf"));
  forest.input_names_ = f.read_strings("input_names");
  forest.output_names_ = f.read_strings("output_names");
  forest.n_inputs_ = static_cast<int>(forest.input_names_.size());
  forest.n_outputs_ = static_cast<int>(forest.output_names_.size());
  const int p = forest.n_inputs_, q = forest.n_outputs_;

  // Trees, checked so that a corrupted file cannot send a descent out of bounds
  const auto groups = f.read<std::int64_t>("trees/group_tree_begin");
  forest.tree_begin_ = f.read<std::int64_t>("trees/tree_node_begin");
  const auto feature = f.read<std::int32_t>("trees/node_feature");
  const auto value = f.read<double>("trees/node_value");
  const auto child = f.read<std::int32_t>("trees/node_child");
  forest.leaf_values_ = f.read<double>("trees/leaf_values");
  const std::size_t n = feature.size();
  const int k = forest.values_per_leaf_;
  const int n_groups = s.mode == MultiOutput::joint ? 1 : q;
  const auto& tb = forest.tree_begin_;
  const bool ok_sizes = value.size() == n && child.size() == n && n > 0 && p > 0 && q > 0 &&
                        k == (s.mode == MultiOutput::joint ? q : 1) &&
                        groups.size() == static_cast<std::size_t>(n_groups) + 1 && groups.front() == 0 &&
                        groups.back() + 1 == static_cast<std::int64_t>(tb.size()) && tb.front() == 0 &&
                        tb.back() == static_cast<std::int64_t>(n);
  if (!ok_sizes) fail(file, "trees/*", "inconsistent array sizes", "the layout of docs/formats.md §4.1");
  for (const auto g : groups) forest.group_tree_begin_.push_back(static_cast<int>(g));
  forest.nodes_.resize(n);
  for (std::size_t t = 0; t + 1 < tb.size(); ++t) {
    const std::int64_t size = tb[t + 1] - tb[t];
    if (size < 1) fail(file, "trees/tree_node_begin", "an empty tree " + std::to_string(t), "nodes");
    for (std::int64_t j = tb[t]; j < tb[t + 1]; ++j) {
      const bool leaf = feature[j] < 0;
      const bool ok = leaf ? (k == 1 || (child[j] >= 0 && static_cast<std::size_t>(child[j]) + k <=
                                                               forest.leaf_values_.size()))
                           : (feature[j] < p && child[j] > j - tb[t] && child[j] + 1 < size &&
                              std::isfinite(value[j]));
      if (!ok) fail(file, "trees node " + std::to_string(j), "an invalid node", "a valid tree");
      forest.nodes_[j] = Node{value[j], leaf ? -1 : feature[j], child[j]};
    }
  }

  // Scores
  h5::Shape shape;
  const auto mdi = f.read<double>("importance/mdi", &shape);
  if (mdi.size() != static_cast<std::size_t>(p) * q) fail(file, "importance/mdi", "wrong shape", "p x q");
  forest.mdi_.resize(p, q);
  for (int i = 0; i < p; ++i)
    for (int o = 0; o < q; ++o) forest.mdi_(i, o) = mdi[static_cast<std::size_t>(i) * q + o];
  const auto oob = f.read<double>("score/oob_r2");
  if (oob.size() != static_cast<std::size_t>(q)) fail(file, "score/oob_r2", "wrong size", "q");
  forest.oob_r2_ = Eigen::Map<const Eigen::VectorXd>(oob.data(), q);
  forest.prepare();
  return forest;
}

}  // namespace drilos::ml
