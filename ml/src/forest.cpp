// Forest training (parallel over trees, one derived seed per tree) and prediction
// (iterative descent over flat node arrays, no allocation per point).
#include "drilos/ml/forest.hpp"

#include <omp.h>

#include <cmath>
#include <limits>
#include <set>

#include "drilos/base/error.hpp"
#include "drilos/base/random.hpp"
#include "huge_pages.hpp"
#include "tree_builder.hpp"

namespace drilos::ml {

const char* to_string(MultiOutput mode) {
  return mode == MultiOutput::joint ? "joint" : "per_output";
}

MultiOutput multi_output_from_string(const std::string& name) {
  if (name == "joint") return MultiOutput::joint;
  if (name == "per_output") return MultiOutput::per_output;
  fail("", "multi-output mode", "'" + name + "'", "'joint' or 'per_output'");
}

namespace {

int threads_for(int requested) { return requested > 0 ? requested : omp_get_max_threads(); }

void check_settings(const ForestSettings& s, int p) {
  const auto bad = [](const std::string& key, long long v, const std::string& expected) {
    fail("forest settings", key, std::to_string(v), expected);
  };
  if (s.n_trees < 1) bad("n_trees", s.n_trees, ">= 1");
  if (s.max_depth < 1) bad("max_depth", s.max_depth, ">= 1 (the root alone has depth 0)");
  if (s.min_samples_split < 2) bad("min_samples_split", s.min_samples_split, ">= 2");
  if (s.min_samples_leaf < 1) bad("min_samples_leaf", s.min_samples_leaf, ">= 1");
  if (s.max_features < 0 || s.max_features > p)
    bad("max_features", s.max_features, "0 (all) .. " + std::to_string(p) + " (number of inputs)");
  if (s.n_threads < 0) bad("n_threads", s.n_threads, ">= 0 (0 = OpenMP default)");
}

std::vector<std::string> check_names(std::vector<std::string> names, int count, const char* what,
                                     const char* prefix) {
  if (names.empty())
    for (int i = 0; i < count; ++i) names.push_back(prefix + std::to_string(i + 1));
  if (static_cast<int>(names.size()) != count)
    fail("forest", what, std::to_string(names.size()) + " names",
         std::to_string(count) + " (one per column)");
  std::set<std::string> seen;
  for (const auto& nm : names)
    if (nm.empty() || !seen.insert(nm).second)
      fail("forest", what, "'" + nm + "' (empty or repeated)", "unique non-empty names");
  return names;
}

void check_finite(const Eigen::MatrixXd& M, const char* what) {
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      if (!std::isfinite(M(i, j)))
        fail("forest training data", std::string(what) + " row " + std::to_string(i) + " column " +
                                         std::to_string(j),
             std::to_string(M(i, j)), "a finite number");
}

using detail::descend;

}  // namespace

// Friend of Forest: assembles grown trees into the flat arrays.
struct ForestBuilder {
  static Forest fit(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const ForestSettings& s,
                    std::vector<std::string> in_names, std::vector<std::string> out_names);
};

Forest ForestBuilder::fit(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y,
                          const ForestSettings& s, std::vector<std::string> in_names,
                          std::vector<std::string> out_names) {
  // Validate shapes, values and settings
  const int n = static_cast<int>(X.rows());
  const int p = static_cast<int>(X.cols());
  const int q = static_cast<int>(Y.cols());
  if (n == 0) fail("forest training data", "", "0 samples (empty training set)", ">= 1 sample");
  if (Y.rows() != X.rows())
    fail("forest training data", "outputs", std::to_string(Y.rows()) + " rows",
         std::to_string(n) + " (as many as the inputs)");
  if (p == 0) fail("forest training data", "inputs", "0 columns", ">= 1");
  if (q == 0) fail("forest training data", "outputs", "0 columns", ">= 1");
  check_settings(s, p);
  check_finite(X, "inputs");
  check_finite(Y, "outputs");

  Forest forest;
  forest.n_inputs_ = p;
  forest.n_outputs_ = q;
  forest.n_train_ = n;
  forest.settings_ = s;
  forest.input_names_ = check_names(std::move(in_names), p, "input names", "x");
  forest.output_names_ = check_names(std::move(out_names), q, "output names", "y");

  // Standardised criterion targets T = (Y − mean) / sd (population sd; 1 when constant)
  Eigen::VectorXd mu = Y.colwise().mean();
  Eigen::VectorXd sd(q);
  for (int o = 0; o < q; ++o) {
    const double var = (Y.col(o).array() - mu(o)).square().mean();
    sd(o) = var > 0.0 ? std::sqrt(var) : 1.0;
  }
  const bool joint = s.mode == MultiOutput::joint;
  const int n_groups = joint ? 1 : q;
  const int k = joint ? q : 1;
  forest.values_per_leaf_ = k;
  // Row-major copies per group: group g holds outputs [g*k .. g*k + k) (joint: all)
  std::vector<std::vector<double>> T(n_groups), Yr(n_groups);
  for (int g = 0; g < n_groups; ++g) {
    T[g].resize(static_cast<std::size_t>(n) * k);
    Yr[g].resize(static_cast<std::size_t>(n) * k);
    for (int i = 0; i < n; ++i)
      for (int o = 0; o < k; ++o) {
        const int c = joint ? o : g;
        Yr[g][static_cast<std::size_t>(i) * k + o] = Y(i, c);
        T[g][static_cast<std::size_t>(i) * k + o] = (Y(i, c) - mu(c)) / sd(c);
      }
  }
  const std::vector<int> sorted = detail::presort(X);

  // Grow every tree; tree t of every group uses derive_seed(seed, t), as scikit-learn's
  // MultiOutputRegressor does with an integer random_state (same bootstrap per output).
  // Each thread appends its trees to its own arena, sized up front for an even share (a
  // tree has at most 2 m − 1 nodes, m ≈ 0.632 n distinct samples with bootstrap, at most n;
  // only touched pages cost memory, and an arena that runs out grows).
  const int n_tasks = n_groups * s.n_trees;
  const int n_threads = threads_for(s.n_threads);
  std::vector<detail::GrownTree> grown(static_cast<std::size_t>(n_tasks));
  std::vector<detail::TreeArena> arenas(static_cast<std::size_t>(n_threads));
#pragma omp parallel num_threads(n_threads)
  {
    const auto ws = detail::make_workspace();  // scratch reused by this thread's trees
    const int tid = omp_get_thread_num();
    detail::TreeArena& arena = arenas[static_cast<std::size_t>(tid)];
    {
      const int team = omp_get_num_threads();
      const auto share = static_cast<std::size_t>((n_tasks + team - 1) / team);
      const auto n_all = static_cast<std::size_t>(n);
      const std::size_t m_max = s.bootstrap ? std::min(n_all, static_cast<std::size_t>(0.64 * n) + 16) : n_all;
      detail::clear_and_reserve_huge(arena.nodes, share * 2 * m_max);
    }
#pragma omp for schedule(dynamic, 1)
    for (int task = 0; task < n_tasks; ++task) {
      const int g = task / s.n_trees;
      const int t = task % s.n_trees;
      detail::TrainingData data{X.data(), T[g].data(), Yr[g].data(), n, p, k, &sorted};
      grown[task] = detail::grow_tree(data, s, derive_seed(s.seed, static_cast<std::uint64_t>(t)), *ws, arena);
      grown[task].arena = tid;
    }
  }

  // Concatenate into flat arrays (task order, independent of the thread count). When one
  // arena holds every tree in task order (one thread), the forest takes its arrays over.
  std::size_t n_nodes = 0, n_leaf_values = 0;
  for (const auto& gt : grown) {
    n_nodes += gt.node_end - gt.node_begin;
    n_leaf_values += gt.leaf_end - gt.leaf_begin;
  }
  if (n_leaf_values > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()) ||
      n_nodes > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    fail("forest", "size", std::to_string(n_nodes) + " nodes", "< 2^31 nodes and leaf values");
  bool one_arena = true;
  for (std::size_t task = 0, at = 0; task < grown.size(); ++task) {
    const auto& gt = grown[task];
    one_arena = one_arena && gt.arena == grown[0].arena && gt.node_begin == at;
    at = gt.node_end;
  }
  forest.tree_begin_.push_back(0);
  if (one_arena) {
    detail::TreeArena& a = arenas[static_cast<std::size_t>(grown[0].arena)];
    forest.nodes_ = std::move(a.nodes);
    forest.leaf_values_ = std::move(a.leaf_values);
    for (const auto& gt : grown) forest.tree_begin_.push_back(static_cast<std::int64_t>(gt.node_end));
  } else {
    detail::clear_and_reserve_huge(forest.nodes_, n_nodes);
    detail::clear_and_reserve_huge(forest.leaf_values_, n_leaf_values);
    for (const auto& gt : grown) {
      const detail::TreeArena& a = arenas[static_cast<std::size_t>(gt.arena)];
      // Leaf offsets from the arena's leaf values to the forest's
      const auto shift =
          static_cast<std::int64_t>(forest.leaf_values_.size()) - static_cast<std::int64_t>(gt.leaf_begin);
      for (std::size_t j = gt.node_begin; j < gt.node_end; ++j) {
        Node nd = a.nodes[j];
        if (nd.feature < 0 && k > 1) nd.child = static_cast<std::int32_t>(nd.child + shift);
        forest.nodes_.push_back(nd);
      }
      forest.leaf_values_.insert(forest.leaf_values_.end(),
                                 a.leaf_values.begin() + static_cast<std::ptrdiff_t>(gt.leaf_begin),
                                 a.leaf_values.begin() + static_cast<std::ptrdiff_t>(gt.leaf_end));
      forest.tree_begin_.push_back(static_cast<std::int64_t>(forest.nodes_.size()));
    }
  }
  arenas.clear();
  for (int g = 0; g <= n_groups; ++g) forest.group_tree_begin_.push_back(g * s.n_trees);

  // MDI: per tree, each output's decreases normalised to sum 1; mean over trees; renormalised
  forest.mdi_ = Eigen::MatrixXd::Zero(p, q);
  for (int task = 0; task < n_tasks; ++task) {
    const int g = task / s.n_trees;
    const Eigen::MatrixXd& dec = grown[task].impurity_decrease;
    for (int o = 0; o < k; ++o) {
      const double total = dec.col(o).sum();
      if (total > 0.0) forest.mdi_.col(joint ? o : g) += dec.col(o) / total;
    }
  }
  for (int o = 0; o < q; ++o) {
    const double total = forest.mdi_.col(o).sum();
    if (total > 0.0) forest.mdi_.col(o) /= total;
  }

  // Out-of-bag R²: each sample predicted by the trees that did not draw it
  forest.oob_r2_ = Eigen::VectorXd::Constant(q, std::numeric_limits<double>::quiet_NaN());
  if (s.bootstrap && s.oob_score) {
    // Sums in task order (independent of the thread count)
    Eigen::MatrixXd oob_sum = Eigen::MatrixXd::Zero(n, q);
    Eigen::MatrixXi oob_count = Eigen::MatrixXi::Zero(n, q);
    for (int task = 0; task < n_tasks; ++task) {
      const int g = task / s.n_trees;
      const double* v = grown[task].oob_values.data();
      for (int i = 0; i < n; ++i) {
        if (grown[task].in_bag[i]) continue;
        for (int o = 0; o < k; ++o) {
          const int c = joint ? o : g;
          oob_sum(i, c) += *v++;
          ++oob_count(i, c);
        }
      }
    }
    for (int o = 0; o < q; ++o) {
      double ss_res = 0.0, sum = 0.0, sum2 = 0.0;
      int used = 0;
      for (int i = 0; i < n; ++i) {
        if (oob_count(i, o) == 0) continue;
        const double pred = oob_sum(i, o) / oob_count(i, o);
        ss_res += (Y(i, o) - pred) * (Y(i, o) - pred);
        sum += Y(i, o);
        ++used;
      }
      if (used < 2) continue;
      const double mean = sum / used;
      for (int i = 0; i < n; ++i)
        if (oob_count(i, o) > 0) sum2 += (Y(i, o) - mean) * (Y(i, o) - mean);
      forest.oob_r2_(o) = sum2 > 0.0 ? 1.0 - ss_res / sum2 : (ss_res == 0.0 ? 1.0 : 0.0);
    }
  }
  forest.prepare();
  return forest;
}

Forest Forest::fit(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const ForestSettings& settings,
                   std::vector<std::string> input_names, std::vector<std::string> output_names) {
  return ForestBuilder::fit(X, Y, settings, std::move(input_names), std::move(output_names));
}

Eigen::MatrixXd Forest::predict(const Eigen::MatrixXd& X) const {
  if (X.cols() != n_inputs_)
    fail("forest prediction", "inputs", std::to_string(X.cols()) + " columns",
         std::to_string(n_inputs_) + " (as trained)");
  const int m = static_cast<int>(X.rows());
  Eigen::MatrixXd Yp(m, n_outputs_);
  // The table when it already exists (same bits either way), never built here
  const bool use_table = table_->ready.load(std::memory_order_acquire);
#pragma omp parallel num_threads(threads_for(settings_.n_threads)) if (m > 64)
  {
    std::vector<double> x(static_cast<std::size_t>(n_inputs_)), y(static_cast<std::size_t>(n_outputs_));
#pragma omp for schedule(static)
    for (int i = 0; i < m; ++i) {
      for (int f = 0; f < n_inputs_; ++f) x[f] = X(i, f);
      if (use_table) predict(x.data(), y.data());
      else predict_trees(x.data(), y.data());
      for (int o = 0; o < n_outputs_; ++o) Yp(i, o) = y[o];
    }
  }
  return Yp;
}

Eigen::MatrixXd Forest::predict_sd(const Eigen::MatrixXd& X) const {
  if (X.cols() != n_inputs_)
    fail("forest prediction", "inputs", std::to_string(X.cols()) + " columns",
         std::to_string(n_inputs_) + " (as trained)");
  const int m = static_cast<int>(X.rows());
  Eigen::MatrixXd S(m, n_outputs_);
  const bool use_table = table_->ready.load(std::memory_order_acquire);
#pragma omp parallel num_threads(threads_for(settings_.n_threads)) if (m > 64)
  {
    std::vector<double> x(static_cast<std::size_t>(n_inputs_)), mean(static_cast<std::size_t>(n_outputs_)),
        sd(static_cast<std::size_t>(n_outputs_));
#pragma omp for schedule(static)
    for (int i = 0; i < m; ++i) {
      for (int f = 0; f < n_inputs_; ++f) x[f] = X(i, f);
      if (use_table) predict_spread(x.data(), mean.data(), sd.data());
      else predict_spread_trees(x.data(), mean.data(), sd.data());
      for (int o = 0; o < n_outputs_; ++o) S(i, o) = sd[o];
    }
  }
  return S;
}

}  // namespace drilos::ml
