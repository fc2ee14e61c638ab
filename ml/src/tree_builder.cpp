// One CART regression tree (Breiman et al. 1984) grown depth-first on a bootstrap sample.
//
// The distinct drawn samples are copied into local arrays (weights = bootstrap counts).
// For every feature the tree keeps the local sample ids of each node sorted by that
// feature, in one array per feature where a node owns a contiguous range [b, e). The exact
// best split of a node is then one sweep per feature over its range; after the split each
// feature's range is partitioned stably in place (left ids first), so the children's ranges
// stay sorted without re-sorting (the presorting of Breiman's CART and of scikit-learn's
// old "presort" option; ranger sorts per node instead).
//
// Criterion: weighted squared error summed over the k (standardised) outputs. Minimising
// the children's SSE equals maximising  Σ_o [ S_L,o² / W_L + S_R,o² / W_R ]  where S are
// weighted sums of the targets and W the summed weights (the parent's terms are constant).
#include "tree_builder.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <numeric>

#include "drilos/base/random.hpp"

namespace drilos::ml::detail {
namespace {

// Local (in-bag) copy of the data for one tree.
struct LocalData {
  int m = 0;                    // distinct samples drawn
  int p = 0;
  int k = 0;
  std::vector<double> x;        // p x m, feature-major
  std::vector<double> t;        // m x k criterion targets
  std::vector<double> y;        // m x k leaf targets
  std::vector<double> w;        // m bootstrap counts
  std::vector<int> order;       // p x m local ids, each node's range sorted per feature
};

struct BestSplit {
  int feature = -1;
  int pos = -1;                 // last sorted position (in the feature's order) going left
  double threshold = 0.0;
  double proxy = -1.0;
};

// Best split over one feature's sorted range [b, e): returns true when it beats `best`.
// K > 0: number of outputs known at compile time; K == 0: runtime k.
template <int K>
void sweep_feature(const LocalData& d, int f, int b, int e, double w_node, const double* s_node,
                   int min_leaf, double* s_left, BestSplit& best, double* best_s_left) {
  const int k = K > 0 ? K : d.k;
  const int* ord = d.order.data() + static_cast<std::size_t>(f) * d.m;
  const double* xf = d.x.data() + static_cast<std::size_t>(f) * d.m;
  std::fill(s_left, s_left + k, 0.0);
  double w_left = 0.0;
  const int n_node = e - b;
  for (int i = b; i < e - 1; ++i) {
    // Move sample ord[i] to the left child
    const int id = ord[i];
    const double wi = d.w[id];
    w_left += wi;
    const double* ti = d.t.data() + static_cast<std::size_t>(id) * k;
    for (int o = 0; o < k; ++o) s_left[o] += wi * ti[o];
    const int n_left = i - b + 1;
    if (n_left < min_leaf) continue;
    if (n_node - n_left < min_leaf) break;
    // Only between distinct values
    const double x_here = xf[id];
    const double x_next = xf[ord[i + 1]];
    if (!(x_here < x_next)) continue;
    // Proxy Σ_o S_L,o²/W_L + S_R,o²/W_R (two divisions for all outputs)
    const double w_right = w_node - w_left;
    double sl2 = 0.0, sr2 = 0.0;
    for (int o = 0; o < k; ++o) {
      const double sr = s_node[o] - s_left[o];
      sl2 += s_left[o] * s_left[o];
      sr2 += sr * sr;
    }
    const double proxy = sl2 / w_left + sr2 / w_right;
    if (proxy > best.proxy) {
      best.proxy = proxy;
      best.feature = f;
      best.pos = i;
      // Midpoint threshold; if rounding lands on the upper value, use the lower one
      double thr = 0.5 * (x_here + x_next);
      if (!(thr < x_next)) thr = x_here;
      best.threshold = thr;
      std::copy(s_left, s_left + k, best_s_left);
    }
  }
}

template <int K>
GrownTree grow(const TrainingData& data, const ForestSettings& s, std::uint64_t seed) {
  const int n = data.n;
  const int p = data.p;
  const int k = K > 0 ? K : data.k;
  Rng rng(seed);
  GrownTree tree;

  // Bootstrap counts: n draws with replacement (or every sample once)
  std::vector<std::uint32_t> count(static_cast<std::size_t>(n), s.bootstrap ? 0u : 1u);
  if (s.bootstrap)
    for (int i = 0; i < n; ++i) ++count[rng.below(static_cast<std::uint64_t>(n))];
  if (s.bootstrap) {
    tree.in_bag.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) tree.in_bag[i] = count[i] > 0 ? 1 : 0;
  }

  // Local copies of the drawn samples
  LocalData d;
  d.p = p;
  d.k = k;
  std::vector<int> local_of(static_cast<std::size_t>(n), -1);
  for (int i = 0; i < n; ++i)
    if (count[i] > 0) local_of[i] = d.m++;
  const int m = d.m;
  d.x.resize(static_cast<std::size_t>(p) * m);
  d.t.resize(static_cast<std::size_t>(m) * k);
  d.y.resize(static_cast<std::size_t>(m) * k);
  d.w.resize(static_cast<std::size_t>(m));
  for (int i = 0; i < n; ++i) {
    const int l = local_of[i];
    if (l < 0) continue;
    d.w[l] = count[i];
    for (int f = 0; f < p; ++f)
      d.x[static_cast<std::size_t>(f) * m + l] = data.X[static_cast<std::size_t>(f) * n + i];
    for (int o = 0; o < k; ++o) {
      d.t[static_cast<std::size_t>(l) * k + o] = data.T[static_cast<std::size_t>(i) * k + o];
      d.y[static_cast<std::size_t>(l) * k + o] = data.Y[static_cast<std::size_t>(i) * k + o];
    }
  }
  // Sorted local ids per feature, filtered from the forest-wide presort
  d.order.resize(static_cast<std::size_t>(p) * m);
  for (int f = 0; f < p; ++f) {
    const int* sorted = data.sorted->data() + static_cast<std::size_t>(f) * n;
    int* out = d.order.data() + static_cast<std::size_t>(f) * m;
    for (int j = 0; j < n; ++j)
      if (local_of[sorted[j]] >= 0) *out++ = local_of[sorted[j]];
  }

  // Scratch, sized once per tree
  std::vector<double> s_node(static_cast<std::size_t>(k)), s_left(static_cast<std::size_t>(k)),
      best_s_left(static_cast<std::size_t>(k));
  std::vector<std::uint8_t> goes_left(static_cast<std::size_t>(m), 0);
  std::vector<int> right_buffer(static_cast<std::size_t>(m));
  std::vector<int> features(static_cast<std::size_t>(p));
  tree.impurity_decrease = Eigen::MatrixXd::Zero(p, k);
  const bool all_features = s.max_features <= 0 || s.max_features >= p;
  const int min_leaf = std::max(1, s.min_samples_leaf);

  struct Pending {
    int node, b, e, depth;
  };
  std::vector<Pending> stack;
  stack.push_back({0, 0, m, 0});
  tree.nodes.push_back(Node{0.0, -1, 0});

  while (!stack.empty()) {
    const Pending cur = stack.back();
    stack.pop_back();
    const int* ids = d.order.data() + cur.b;  // node's samples (feature 0 order)
    const int n_node = cur.e - cur.b;

    // Node sums: weight and weighted criterion targets
    double w_node = 0.0;
    std::fill(s_node.begin(), s_node.end(), 0.0);
    for (int j = 0; j < n_node; ++j) {
      const int id = ids[j];
      w_node += d.w[id];
      const double* tj = d.t.data() + static_cast<std::size_t>(id) * k;
      for (int o = 0; o < k; ++o) s_node[o] += d.w[id] * tj[o];
    }

    // Stopping rules: too few samples, depth limit, identical targets
    bool leaf = n_node < s.min_samples_split || n_node < 2 * min_leaf || cur.depth >= s.max_depth;
    if (!leaf) {
      bool pure = true;
      const double* y0 = d.y.data() + static_cast<std::size_t>(ids[0]) * k;
      for (int j = 1; j < n_node && pure; ++j) {
        const double* yj = d.y.data() + static_cast<std::size_t>(ids[j]) * k;
        for (int o = 0; o < k; ++o)
          if (yj[o] != y0[o]) pure = false;
      }
      leaf = pure;
    }

    // Exact best split over the tried features (constant features do not count)
    BestSplit best;
    if (!leaf) {
      std::iota(features.begin(), features.end(), 0);
      int visited = 0;
      for (int i = 0; i < p; ++i) {
        if (!all_features) {
          if (visited >= s.max_features) break;
          const int j = i + static_cast<int>(rng.below(static_cast<std::uint64_t>(p - i)));
          std::swap(features[i], features[j]);
        }
        const int f = features[i];
        const int* ord = d.order.data() + static_cast<std::size_t>(f) * m;
        const double* xf = d.x.data() + static_cast<std::size_t>(f) * m;
        if (!(xf[ord[cur.b]] < xf[ord[cur.e - 1]])) continue;  // constant in this node
        ++visited;
        sweep_feature<K>(d, f, cur.b, cur.e, w_node, s_node.data(), min_leaf, s_left.data(), best,
                         best_s_left.data());
      }
      leaf = best.feature < 0;
    }

    if (leaf) {
      // Leaf value: weighted mean of the targets in output units
      double sy[K > 0 ? K : 1] = {};
      std::vector<double> sy_dyn;
      double* acc = sy;
      if (K == 0) {
        sy_dyn.assign(static_cast<std::size_t>(k), 0.0);
        acc = sy_dyn.data();
      }
      for (int j = 0; j < n_node; ++j) {
        const int id = ids[j];
        const double* yj = d.y.data() + static_cast<std::size_t>(id) * k;
        for (int o = 0; o < k; ++o) acc[o] += d.w[id] * yj[o];
      }
      Node& nd = tree.nodes[cur.node];
      nd.feature = -1;
      if (k == 1) {
        nd.value = acc[0] / w_node;
        nd.child = 0;
      } else {
        nd.value = 0.0;
        nd.child = static_cast<std::int32_t>(tree.leaf_values.size());
        for (int o = 0; o < k; ++o) tree.leaf_values.push_back(acc[o] / w_node);
      }
      continue;
    }

    // Impurity decrease of each output: S_L²/W_L + S_R²/W_R − S²/W (weighted SSE)
    {
      const int* ord = d.order.data() + static_cast<std::size_t>(best.feature) * m;
      double w_left = 0.0;
      for (int i = cur.b; i <= best.pos; ++i) w_left += d.w[ord[i]];
      const double w_right = w_node - w_left;
      for (int o = 0; o < k; ++o) {
        const double sl = best_s_left[o], sr = s_node[o] - sl;
        tree.impurity_decrease(best.feature, o) +=
            sl * sl / w_left + sr * sr / w_right - s_node[o] * s_node[o] / w_node;
      }
    }

    // Partition every feature's range stably: left ids first
    const int mid = best.pos + 1;
    {
      const int* ord = d.order.data() + static_cast<std::size_t>(best.feature) * m;
      for (int i = cur.b; i < cur.e; ++i) goes_left[ord[i]] = i < mid ? 1 : 0;
    }
    for (int f = 0; f < p; ++f) {
      if (f == best.feature) continue;
      int* ord = d.order.data() + static_cast<std::size_t>(f) * m;
      int write = cur.b, n_right = 0;
      for (int i = cur.b; i < cur.e; ++i) {
        const int id = ord[i];
        if (goes_left[id]) ord[write++] = id;
        else right_buffer[n_right++] = id;
      }
      assert(write == mid);
      std::copy(right_buffer.begin(), right_buffer.begin() + n_right, ord + mid);
    }

    // Children stored next to each other: left = child, right = child + 1
    const int left = static_cast<int>(tree.nodes.size());
    tree.nodes.push_back(Node{0.0, -1, 0});
    tree.nodes.push_back(Node{0.0, -1, 0});
    Node& nd = tree.nodes[cur.node];
    nd.value = best.threshold;
    nd.feature = best.feature;
    nd.child = left;
    stack.push_back({left + 1, mid, cur.e, cur.depth + 1});
    stack.push_back({left, cur.b, mid, cur.depth + 1});
  }
  // Out-of-bag predictions while the tree is hot in cache
  if (s.bootstrap && s.oob_score) {
    std::vector<double> x(static_cast<std::size_t>(p));
    for (int i = 0; i < n; ++i) {
      if (count[i] > 0) continue;
      for (int f = 0; f < p; ++f) x[f] = data.X[static_cast<std::size_t>(f) * n + i];
      const Node* leaf = descend(tree.nodes.data(), x.data());
      if (k == 1) tree.oob_values.push_back(leaf->value);
      else
        for (int o = 0; o < k; ++o) tree.oob_values.push_back(tree.leaf_values[leaf->child + o]);
    }
  }
  return tree;
}

}  // namespace

GrownTree grow_tree(const TrainingData& data, const ForestSettings& settings, std::uint64_t seed) {
  switch (data.k) {
    case 1: return grow<1>(data, settings, seed);
    case 2: return grow<2>(data, settings, seed);
    case 3: return grow<3>(data, settings, seed);
    default: return grow<0>(data, settings, seed);
  }
}

std::vector<int> presort(const Eigen::MatrixXd& X) {
  const int n = static_cast<int>(X.rows());
  const int p = static_cast<int>(X.cols());
  std::vector<int> sorted(static_cast<std::size_t>(n) * p);
  for (int f = 0; f < p; ++f) {
    int* ids = sorted.data() + static_cast<std::size_t>(f) * n;
    std::iota(ids, ids + n, 0);
    std::sort(ids, ids + n, [&](int a, int b) {
      return X(a, f) < X(b, f) || (X(a, f) == X(b, f) && a < b);
    });
  }
  return sorted;
}

}  // namespace drilos::ml::detail
