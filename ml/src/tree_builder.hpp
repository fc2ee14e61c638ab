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

// Nodes and leaf values of the trees one thread grows, appended tree after tree (one large
// allocation per thread instead of one per tree: fresh memory is costly to touch on virtual
// machines, and with one thread the forest takes the arrays over without copying).
struct TreeArena {
  std::vector<Node> nodes;           // each tree root first; child indices local to its tree
  std::vector<double> leaf_values;   // k values per leaf when k > 1 (Node::child: offset here)
};

// One grown tree, before it joins the forest's flat arrays.
struct GrownTree {
  std::size_t node_begin = 0, node_end = 0;  // its nodes in the arena
  std::size_t leaf_begin = 0, leaf_end = 0;  // its leaf values in the arena (k > 1)
  int arena = 0;                             // which arena (set by the caller)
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

// The tree depends on (data, settings, seed) only, not on the workspace, the arena or the
// thread; its nodes and leaf values are appended to `arena`.
GrownTree grow_tree(const TrainingData& data, const ForestSettings& settings, std::uint64_t seed, Workspace& ws,
                    TreeArena& arena);

// Sample ids sorted by each feature (p x n), shared by all trees.
std::vector<int> presort(const Eigen::MatrixXd& X);

}  // namespace drilos::ml::detail
