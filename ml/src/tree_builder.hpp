#pragma once
// Internal: grows one CART regression tree on a bootstrap sample (see tree_builder.cpp).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "drilos/ml/forest.hpp"

namespace drilos::ml::detail {

// Training data shared read-only by every tree of one forest.
struct TrainingData {
  const double* X = nullptr;        // n x p, column-major (Eigen layout)
  const double* T = nullptr;        // n x k criterion targets (standardised), row-major
  const double* Y = nullptr;        // n x k leaf targets in output units, row-major
  int n = 0;                        // samples
  int p = 0;                        // inputs
  int k = 0;                        // outputs in this forest
  const std::vector<int>* sorted = nullptr;  // p x n sample ids sorted by X(:, f), ties by id
};

// One grown tree, before it joins the forest's flat arrays.
struct GrownTree {
  std::vector<Node> nodes;           // root first; child indices local to this tree
  std::vector<double> leaf_values;   // k values per leaf when k > 1 (offsets in Node::child)
  Eigen::MatrixXd impurity_decrease; // p x k, Σ over splits of the decrease in weighted SSE
  std::vector<std::uint8_t> in_bag;  // n flags (1 = drawn); empty without bootstrap
  std::vector<double> oob_values;    // k values per out-of-bag sample, in sample order (if asked)
};

// Descends one tree to its leaf (iterative; children of an internal node at child, child + 1).
inline const Node* descend(const Node* tree, const double* x) {
  const Node* nd = tree;
  while (nd->feature >= 0) nd = tree + nd->child + (x[nd->feature] > nd->value ? 1 : 0);
  return nd;
}

// Scratch of one thread, reused by all the trees it grows (opaque; see tree_builder.cpp).
struct Workspace;
struct WorkspaceDeleter {
  void operator()(Workspace* ws) const;
};
std::unique_ptr<Workspace, WorkspaceDeleter> make_workspace();

// The tree depends on (data, settings, seed) only, not on the workspace or the thread.
GrownTree grow_tree(const TrainingData& data, const ForestSettings& settings, std::uint64_t seed, Workspace& ws);

// Sample ids sorted by each feature (p x n), shared by all trees.
std::vector<int> presort(const Eigen::MatrixXd& X);

}  // namespace drilos::ml::detail
