#pragma once
// Random-forest regressor (Breiman 2001): CART trees with the squared-error criterion and
// the exact best split over sorted feature values, bootstrap samples, one seed per tree
// derived from the forest seed (so the forest does not depend on the thread count).
//
// Two multi-output modes:
//   MultiOutput::joint       one forest whose leaves hold all q outputs; the split
//                            criterion sums the squared error of the outputs after
//                            standardising each one (zero mean, unit variance) so no
//                            output dominates; leaves store the mean in raw units.
//   MultiOutput::per_output  one forest per output (scikit-learn's MultiOutputRegressor),
//                            each with its own seeds, importances per output.
//
//   drilos::ml::ForestSettings s{.n_trees = 200, .max_depth = 50, .seed = 2};
//   auto forest = drilos::ml::Forest::fit(X, Y, s, {"x1", "x2"}, {"y_a", "y_b", "y_c"});
//   double y[3]; forest.predict(x, y);          // one point, no allocation
//   Eigen::MatrixXd Yp = forest.predict(Xtest); // n x q
//   forest.save("forest.h5"); auto again = drilos::ml::Forest::load("forest.h5");
#include <Eigen/Core>
#include <cstdint>
#include <atomic>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace drilos::ml {

namespace detail {
__extension__ typedef __int128 Fixed;  // exact fixed-point sums of leaf values
}

enum class MultiOutput { joint, per_output };

// Training options; defaults are the paper's (§2.6: 200 trees, depth 50, seed 2) with
// scikit-learn's defaults for the rest.
struct ForestSettings {
  int n_trees = 200;                            // trees per forest
  int max_depth = 50;                           // root has depth 0; >= 1
  int min_samples_split = 2;                    // distinct samples needed to split a node
  int min_samples_leaf = 1;                     // distinct samples required in each child
  int max_features = 0;                         // features tried per split; 0 = all
  bool bootstrap = true;                        // n draws with replacement per tree
  std::uint64_t seed = 2;                       // forest seed; tree t uses derive_seed(seed, t)
  MultiOutput mode = MultiOutput::per_output;   // see above
  int n_threads = 0;                            // OpenMP threads for fit/batch predict; 0 = default
  bool oob_score = true;                        // compute out-of-bag R² (needs bootstrap)
  // Prediction table (see Forest::has_table): built on the first single-point prediction
  // when its build memory stays below this; 0 = never. Not stored in forest files.
  std::size_t table_max_bytes = std::size_t{128} << 20;
};

const char* to_string(MultiOutput mode);
MultiOutput multi_output_from_string(const std::string& name);  // "joint" | "per_output"

// One node of a tree, 16 bytes, trees stored contiguously (children after parents).
// Internal node: go to `child` when x[feature] <= value, else to `child + 1`.
// Leaf: feature = -1; single-output forests keep the leaf value in `value`, multi-output
// forests keep the offset of the leaf's q values (in leaf_values) in `child`.
struct Node {
  double value;
  std::int32_t feature;
  std::int32_t child;
};

class Forest {
 public:
  Forest() = default;

  // Trains on X (n x p) and Y (n x q). Names default to x1.., y1.. when empty.
  // Throws drilos::Error on bad settings, empty or non-finite data, size mismatches.
  static Forest fit(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y,
                    const ForestSettings& settings = {},
                    std::vector<std::string> input_names = {},
                    std::vector<std::string> output_names = {});

  // One point: x[n_inputs()] -> y[n_outputs()]; no allocation, thread-safe. Uses the
  // prediction table when there is one, else descends the trees; both give the same bits.
  // x must be finite (NaN compares as "not greater" and goes left at every split).
  void predict(const double* x, double* y) const;
  // One point with the spread across trees: mean and standard deviation (population,
  // over the trees predicting each output) of the per-tree predictions. `mean` is
  // bit-identical to predict().
  void predict_spread(const double* x, double* mean, double* sd) const;
  // The same two, always by descending the trees (blocks of trees in lockstep).
  void predict_trees(const double* x, double* y) const;
  void predict_spread_trees(const double* x, double* mean, double* sd) const;
  // Batch: X (m x p) -> m x q (parallel over rows; uses the table only if already built).
  Eigen::MatrixXd predict(const Eigen::MatrixXd& X) const;
  // Batch spread across trees: m x q standard deviations.
  Eigen::MatrixXd predict_sd(const Eigen::MatrixXd& X) const;

  int n_inputs() const { return n_inputs_; }
  int n_outputs() const { return n_outputs_; }
  const std::vector<std::string>& input_names() const { return input_names_; }
  const std::vector<std::string>& output_names() const { return output_names_; }
  const ForestSettings& settings() const { return settings_; }
  int n_training_samples() const { return n_train_; }
  std::size_t n_nodes() const { return nodes_.size(); }

  // Exact sums: leaf values are multiples of 2^e_o for some e_o per output and span well
  // under 100 bits, so predict sums them as 128-bit integers in units of 2^e_o: the sum
  // over trees is exact, rounded once to double, then divided by the number of trees.
  // Every path (tree descent, prediction table, any order) gives the same bits, and one
  // fully grown tree returns its training targets exactly. (When a forest's leaf values
  // span more than 100 bits, the descent sums doubles in tree order and there is no table.)
  //
  // Prediction table: a forest is constant on the cells of the grid cut by all its split
  // thresholds, so with few inputs the mean (and spread) of every cell can be stored, per
  // forest (one per output in per-output mode); a prediction is then one binary search
  // per input and one read. Cells are filled from per-leaf box corners (a difference array
  // of exact sums) and prefix sums, so the table mean equals the descent bit for bit; the
  // table spread, from E[v²] − mean² in doubles, agrees with the descent's (Welford) to
  // ~1e-9 relative. Built once, thread-safely, by the first single-point predict() or
  // predict_spread() (or by has_table()) when its build memory fits table_max_bytes (means
  // first, spreads if there is room for both); batch prediction uses it once it exists.
  bool has_table() const { return !tables().empty(); }
  bool has_spread_table() const { return has_table() && !tables().front().sd.empty(); }
  std::size_t table_bytes() const;
  // Rebuilds (or drops, with 0) the table for a new size limit.
  void set_table_max_bytes(std::size_t max_bytes);

  // Mean decrease in impurity, p x q, each column normalised to sum 1 (scikit-learn's
  // feature_importances_: per-tree normalised, averaged over trees, renormalised). In joint
  // mode column o is the decrease of output o's (standardised) squared error alone.
  const Eigen::MatrixXd& mdi_importance() const { return mdi_; }
  // Out-of-bag R² per output (q); NaN when not computed (no bootstrap or oob_score off).
  const Eigen::VectorXd& oob_r2() const { return oob_r2_; }

  // HDF5 file (layout in docs/formats.md §4.1); save writes through a temporary + rename.
  void save(const std::filesystem::path& path) const;
  static Forest load(const std::filesystem::path& path);

  // Flat storage, exposed for tests and tools.
  // Group g (one per forest: 1 in joint mode, q in per-output mode) holds trees
  // group_tree_begin_[g] .. group_tree_begin_[g+1]-1; tree t has nodes
  // tree_begin_[t] .. tree_begin_[t+1]-1 (root first), child indices are tree-local.
  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<std::int64_t>& tree_begin() const { return tree_begin_; }
  const std::vector<double>& leaf_values() const { return leaf_values_; }

 private:
  friend struct ForestBuilder;
  int n_inputs_ = 0;
  int n_outputs_ = 0;
  int n_train_ = 0;
  int values_per_leaf_ = 1;                 // q in joint mode, 1 in per-output mode
  ForestSettings settings_;
  std::vector<std::string> input_names_;
  std::vector<std::string> output_names_;
  std::vector<Node> nodes_;                 // all trees, contiguous
  std::vector<std::int64_t> tree_begin_;    // n_trees_total + 1 offsets into nodes_
  std::vector<double> leaf_values_;         // joint mode: q values per leaf [output units]
  std::vector<int> group_tree_begin_;       // n_groups + 1 offsets into trees
  Eigen::MatrixXd mdi_;                     // p x q
  Eigen::VectorXd oob_r2_;                  // q

  // Prediction structures derived from the nodes by prepare() (after fit and load).
  void prepare();
  struct Table;
  std::vector<Table> build_table() const;
  const std::vector<Table>& tables() const;  // builds on first use
  std::int64_t table_cell(const Table& table, const double* x) const;  // cell of x in a table
  // Descent layout: per tree breadth-first, leaves loop onto themselves (value +inf,
  // feature 0, child = own index) so a block of trees can descend in lockstep without
  // branches; walk_leaf_value_ (one output) or walk_leaf_offset_ (joint) per node.
  std::vector<Node> walk_nodes_;
  std::vector<double> walk_leaf_value_;
  std::vector<std::int32_t> walk_leaf_offset_;
  // Tables, one per forest group: sorted distinct thresholds per input (cut_begin offsets
  // into cuts), row-major cell strides, k means (and k standard deviations) per cell.
  struct Table {
    std::vector<double> cuts;
    std::vector<std::int64_t> cut_begin;
    std::vector<std::int64_t> stride;
    std::vector<double> mean;
    std::vector<double> sd;
  };
  struct TableState {
    std::once_flag once;
    std::atomic<bool> ready{false};
    std::vector<Table> tables;
  };
  std::shared_ptr<TableState> table_ = std::make_shared<TableState>();  // shared by copies
  bool exact_sums_ = false;
  std::vector<int> unit_exp_;                 // per output: fixed-point unit 2^unit_exp_
  std::vector<double> unit_scale_;            // 2^unit_exp_
  std::vector<detail::Fixed> leaf_fixed_;     // per walk node (one output) / per leaf value
};

}  // namespace drilos::ml
