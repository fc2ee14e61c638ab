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
//
// Speed (issue 12): a feature's sweep is two passes, the sequential prefix sums S_L, W_L
// (the same additions in the same order as one running sum, so the same bits), then the
// proxy of every allowed position, independent of each other and vectorised; the node sums
// are feature 0's last prefix sums. Each thread keeps one workspace for all its trees, and
// the partition is branch-free. The trees are bit-identical to the one-pass sweep's.
// Nodes are split breadth-first when every feature is tried (numbered in the forest's
// descent layout order), the out-of-bag samples are partitioned along with each split, and
// the nodes go to the thread's arena (tree_builder.hpp).
#include "tree_builder.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cstring>
#include <numeric>

#include "drilos/base/random.hpp"

namespace drilos::ml::detail {

// Local (in-bag) copy of the data for one tree.
struct LocalData {
  int m = 0;                    // distinct samples drawn
  int p = 0;
  int k = 0;
  std::vector<double> x;        // p x m, feature-major
  std::vector<double> wt;       // m x k weighted criterion targets w * t
  std::vector<double> y;        // m x k leaf targets
  std::vector<double> w;        // m bootstrap counts
  std::vector<int> order;       // p x m local ids, each node's range sorted per feature
};

// Per-position prefix sums of one feature's sweep over a node (j = position − b).
struct Prefix {
  std::vector<double> w;        // Σ w of positions 0..j
  std::vector<double> s;        // k x m: Σ w t of output o over positions 0..j, at o * m + j
  std::vector<double> x;        // x of position j
  std::vector<double> proxy;    // split proxy after position j (−1 where no split is allowed)
  void resize(int m, int k) {
    w.resize(static_cast<std::size_t>(m));
    s.resize(static_cast<std::size_t>(m) * k);
    x.resize(static_cast<std::size_t>(m));
    proxy.resize(static_cast<std::size_t>(m));
  }
};

struct PendingNode {
  int node, b, e, depth;        // node index, its sorted range [b, e), depth
  int ob, oe;                   // its out-of-bag samples: range [ob, oe) of Workspace::oob_ids
};

// Scratch of one thread, reused by every tree it grows (sized for n samples once, so
// later trees neither allocate nor clear it).
struct Workspace {
  std::vector<std::uint32_t> count;   // n bootstrap counts
  std::vector<int> local_of;          // n: local id of each drawn sample, −1 if not drawn
  LocalData d;
  Prefix pre0, pre1;                  // feature 0 (also gives the node sums), the feature swept
  std::vector<std::uint8_t> goes_left;
  std::vector<int> right_buffer;
  std::vector<int> features;
  std::vector<PendingNode> pending;   // nodes to split: a queue (breadth-first) or a stack
  std::vector<int> oob_ids;           // out-of-bag sample ids, each node's range contiguous
  std::vector<int> oob_leaf;          // n: the leaf (local node index) of each out-of-bag sample
};

void WorkspaceDeleter::operator()(Workspace* ws) const { delete ws; }
std::unique_ptr<Workspace, WorkspaceDeleter> make_workspace() {
  return std::unique_ptr<Workspace, WorkspaceDeleter>(new Workspace);
}

namespace {

// Four doubles as one vector (GCC / Clang vector extension)
typedef double V4 __attribute__((vector_size(32)));

struct BestSplit {
  int feature = -1;
  int pos = -1;                 // last sorted position (in the feature's order) going left
  double threshold = 0.0;
  double proxy = -1.0;
  double w_left = 0.0;          // summed weight going left
};

// Prefix sums over positions b .. b + count − 1 of feature f's order (x of one more when
// `extra_x`); the sums are the sequential ones the criterion is defined by, so they do not
// depend on how the loops are arranged.
template <int K>
void prefix_sums(const LocalData& d, int f, int b, int count, bool extra_x, Prefix& pre) {
  const int k = K > 0 ? K : d.k;
  const std::size_t m = static_cast<std::size_t>(d.m);
  const int* ord = d.order.data() + static_cast<std::size_t>(f) * m + b;
  const double* xf = d.x.data() + static_cast<std::size_t>(f) * m;
  double w_run = 0.0;
  double s_run[K > 0 ? K : 1] = {};
  std::vector<double> s_dyn;
  double* acc = s_run;
  if (K == 0) {
    s_dyn.assign(static_cast<std::size_t>(k), 0.0);
    acc = s_dyn.data();
  }
  double* pw = pre.w.data();
  double* px = pre.x.data();
  double* ps = pre.s.data();
  for (int j = 0; j < count; ++j) {
    const int id = ord[j];
    w_run += d.w[id];
    pw[j] = w_run;
    px[j] = xf[id];
    const double* wt = d.wt.data() + static_cast<std::size_t>(id) * k;
    for (int o = 0; o < k; ++o) {
      acc[o] += wt[o];
      ps[o * m + j] = acc[o];
    }
  }
  if (extra_x) px[count] = xf[ord[count]];
}

// Best split of feature f over the node's range [b, e) from its prefix sums: the first
// position with the largest proxy  Σ_o S_L,o²/W_L + S_R,o²/W_R  among those between two
// distinct values with at least min_leaf samples on each side; replaces `best` when larger.
template <int K>
void best_split(const LocalData& d, int f, int b, int e, double w_node, const double* s_node, int min_leaf,
                Prefix& pre, BestSplit& best, double* best_s_left) {
  const int k = K > 0 ? K : d.k;
  const std::size_t m = static_cast<std::size_t>(d.m);
  const int j_lo = min_leaf - 1, j_hi = e - b - min_leaf - 1;  // allowed last-left positions
  const double* pw = pre.w.data();
  const double* px = pre.x.data();
  const double* ps = pre.s.data();
  double* proxy = pre.proxy.data();
  double sn[K > 0 ? K : 1];
  if (K > 0)
    for (int o = 0; o < k; ++o) sn[o] = s_node[o];
  const double* sno = K > 0 ? sn : s_node;
  // Independent per position (vectorised): two divisions for all outputs
  for (int j = j_lo; j <= j_hi; ++j) {
    const double w_left = pw[j];
    const double w_right = w_node - w_left;
    double sl2 = 0.0, sr2 = 0.0;
    for (int o = 0; o < k; ++o) {
      const double sl = ps[o * m + j];
      const double sr = sno[o] - sl;
      sl2 += sl * sl;
      sr2 += sr * sr;
    }
    const double pr = sl2 / w_left + sr2 / w_right;
    proxy[j] = px[j] < px[j + 1] ? pr : -1.0;
  }
  // First position of the largest proxy: the maximum (in vector lanes; proxies are finite,
  // so the order of the comparisons does not matter), then the first position holding it
  double top = -1.0;
  int j = j_lo;
  {
    V4 m0 = {-1.0, -1.0, -1.0, -1.0}, m1 = m0;
    for (; j + 8 <= j_hi + 1; j += 8) {
      V4 a, c;
      std::memcpy(&a, proxy + j, sizeof a);
      std::memcpy(&c, proxy + j + 4, sizeof c);
      m0 = a > m0 ? a : m0;
      m1 = c > m1 ? c : m1;
    }
    m0 = m1 > m0 ? m1 : m0;
    for (int l = 0; l < 4; ++l) top = m0[l] > top ? m0[l] : top;
  }
  for (; j <= j_hi; ++j) top = proxy[j] > top ? proxy[j] : top;
  if (!(top > best.proxy)) return;
  int at = j_lo;
  while (proxy[at] != top) ++at;
  best.proxy = top;
  best.feature = f;
  best.pos = b + at;
  best.w_left = pw[at];
  // Midpoint threshold; if rounding lands on the upper value, use the lower one
  const double x_here = px[at], x_next = px[at + 1];
  double thr = 0.5 * (x_here + x_next);
  if (!(thr < x_next)) thr = x_here;
  best.threshold = thr;
  for (int o = 0; o < k; ++o) best_s_left[o] = ps[o * m + at];
}

template <int K>
GrownTree grow(const TrainingData& data, const ForestSettings& s, std::uint64_t seed, Workspace& ws,
               TreeArena& arena) {
  const int n = data.n;
  const int p = data.p;
  const int k = K > 0 ? K : data.k;
  Rng rng(seed);
  GrownTree tree;

  // Scratch for up to n distinct samples (sized by the thread's first tree)
  if (ws.count.size() != static_cast<std::size_t>(n) || ws.d.p != p || ws.d.k != k) {
    ws.count.resize(static_cast<std::size_t>(n));
    ws.local_of.resize(static_cast<std::size_t>(n));
    ws.d.p = p;
    ws.d.k = k;
    ws.d.x.resize(static_cast<std::size_t>(p) * n);
    ws.d.wt.resize(static_cast<std::size_t>(n) * k);
    ws.d.y.resize(static_cast<std::size_t>(n) * k);
    ws.d.w.resize(static_cast<std::size_t>(n));
    ws.d.order.resize(static_cast<std::size_t>(p) * n);
    ws.pre0.resize(n, k);
    if (p > 1) ws.pre1.resize(n, k);
    ws.goes_left.resize(static_cast<std::size_t>(n));
    ws.right_buffer.resize(static_cast<std::size_t>(n));
    ws.features.resize(static_cast<std::size_t>(p));
    ws.oob_ids.resize(static_cast<std::size_t>(n));
    ws.oob_leaf.resize(static_cast<std::size_t>(n));
  }

  // Bootstrap counts: n draws with replacement (or every sample once)
  std::vector<std::uint32_t>& count = ws.count;
  std::fill(count.begin(), count.end(), s.bootstrap ? 0u : 1u);
  if (s.bootstrap)
    for (int i = 0; i < n; ++i) ++count[rng.below(static_cast<std::uint64_t>(n))];
  if (s.bootstrap) {
    tree.in_bag.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) tree.in_bag[i] = count[i] > 0 ? 1 : 0;
  }

  // Local copies of the drawn samples (arrays of stride m inside the n-sized scratch)
  LocalData& d = ws.d;
  d.m = 0;
  std::vector<int>& local_of = ws.local_of;
  for (int i = 0; i < n; ++i) local_of[i] = count[i] > 0 ? d.m++ : -1;
  const int m = d.m;
  for (int i = 0; i < n; ++i) {
    const int l = local_of[i];
    if (l < 0) continue;
    d.w[l] = count[i];
    for (int f = 0; f < p; ++f)
      d.x[static_cast<std::size_t>(f) * m + l] = data.X[static_cast<std::size_t>(f) * n + i];
    for (int o = 0; o < k; ++o) {
      d.wt[static_cast<std::size_t>(l) * k + o] = d.w[l] * data.T[static_cast<std::size_t>(i) * k + o];
      d.y[static_cast<std::size_t>(l) * k + o] = data.Y[static_cast<std::size_t>(i) * k + o];
    }
  }
  // Sorted local ids per feature, filtered from the forest-wide presort
  for (int f = 0; f < p; ++f) {
    const int* sorted = data.sorted->data() + static_cast<std::size_t>(f) * n;
    int* out = d.order.data() + static_cast<std::size_t>(f) * m;
    // Branch-free (a third of the samples are not drawn, in no predictable pattern): every
    // id is written, the cursor advances past drawn ones only. A final undrawn id lands at
    // most one past this feature's range, inside the n-sized scratch (m < n when any is
    // undrawn), before the next feature's range is written.
    for (int j = 0; j < n; ++j) {
      const int l = local_of[sorted[j]];
      *out = l;
      out += l >= 0 ? 1 : 0;
    }
  }

  double s_node[K > 0 ? K : 1], best_s_left[K > 0 ? K : 1];
  std::vector<double> s_node_dyn, best_s_left_dyn;
  double* sn = s_node;
  double* bsl = best_s_left;
  if (K == 0) {
    s_node_dyn.resize(static_cast<std::size_t>(k));
    best_s_left_dyn.resize(static_cast<std::size_t>(k));
    sn = s_node_dyn.data();
    bsl = best_s_left_dyn.data();
  }
  Prefix& pre0 = ws.pre0;
  Prefix& pre1 = ws.pre1;
  std::vector<std::uint8_t>& goes_left = ws.goes_left;
  std::vector<int>& right_buffer = ws.right_buffer;
  std::vector<int>& features = ws.features;
  tree.impurity_decrease = Eigen::MatrixXd::Zero(p, k);
  const bool all_features = s.max_features <= 0 || s.max_features >= p;
  const int min_leaf = std::max(1, s.min_samples_leaf);

  // Breadth-first when every feature is tried: nodes are then numbered in breadth-first
  // order, the forest's descent layout, and prepare() need not reorder them; each split
  // depends on the node's samples only, so the order does not change the tree. With a
  // random subset of features per node the draws follow the node order, kept depth-first
  // (as before) so that those trees do not change either.
  const bool breadth_first = all_features;
  std::vector<PendingNode>& pending = ws.pending;
  pending.clear();
  if (breadth_first) pending.reserve(static_cast<std::size_t>(2 * m - 1));
  // Out-of-bag samples travel down with the splits (x > threshold goes right, as in
  // descend()), so that each one's leaf is known when the tree is done
  const bool track_oob = s.bootstrap && s.oob_score;
  std::vector<int>& oob_ids = ws.oob_ids;
  std::vector<int>& oob_leaf = ws.oob_leaf;
  int n_oob = 0;
  if (track_oob)
    for (int i = 0; i < n; ++i) {
      oob_ids[n_oob] = i;
      n_oob += count[i] == 0 ? 1 : 0;
    }
  pending.push_back({0, 0, m, 0, 0, n_oob});
  std::size_t head = 0;  // next node of the queue (breadth-first)
  // Room for the largest possible tree (every leaf holds >= 1 sample), growing geometrically
  std::vector<Node>& nodes = arena.nodes;
  const std::size_t base = nodes.size();
  if (nodes.capacity() < base + static_cast<std::size_t>(2 * m - 1))
    nodes.reserve(std::max(2 * nodes.capacity(), base + static_cast<std::size_t>(2 * m - 1)));
  tree.node_begin = base;
  tree.leaf_begin = arena.leaf_values.size();
  nodes.push_back(Node{0.0, -1, 0});

  while (breadth_first ? head < pending.size() : !pending.empty()) {
    PendingNode cur;
    if (breadth_first) {
      cur = pending[head++];
    } else {
      cur = pending.back();
      pending.pop_back();
    }
    const int* ids = d.order.data() + cur.b;  // node's samples (feature 0 order)
    const int n_node = cur.e - cur.b;

    // Node sums (weight and weighted criterion targets, in feature 0 order): the last
    // prefix sums of feature 0
    prefix_sums<K>(d, 0, cur.b, n_node, false, pre0);
    const double w_node = pre0.w[n_node - 1];
    for (int o = 0; o < k; ++o) sn[o] = pre0.s[static_cast<std::size_t>(o) * m + n_node - 1];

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
      const int n_positions = n_node - min_leaf;  // positions 0 .. n_node − min_leaf − 1 may end the left child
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
        if (n_positions < min_leaf) continue;  // no position leaves min_leaf on both sides
        if (f != 0) prefix_sums<K>(d, f, cur.b, n_positions, true, pre1);
        best_split<K>(d, f, cur.b, cur.e, w_node, sn, min_leaf, f == 0 ? pre0 : pre1, best, bsl);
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
      for (int j = cur.ob; j < cur.oe; ++j) oob_leaf[oob_ids[j]] = cur.node;
      Node& nd = nodes[base + cur.node];
      nd.feature = -1;
      if (k == 1) {
        nd.value = acc[0] / w_node;
        nd.child = 0;
      } else {
        nd.value = 0.0;
        nd.child = static_cast<std::int32_t>(arena.leaf_values.size());
        for (int o = 0; o < k; ++o) arena.leaf_values.push_back(acc[o] / w_node);
      }
      continue;
    }

    // Impurity decrease of each output: S_L²/W_L + S_R²/W_R − S²/W (weighted SSE)
    {
      const double w_left = best.w_left, w_right = w_node - w_left;
      for (int o = 0; o < k; ++o) {
        const double sl = bsl[o], sr = sn[o] - sl;
        tree.impurity_decrease(best.feature, o) += sl * sl / w_left + sr * sr / w_right - sn[o] * sn[o] / w_node;
      }
    }

    // Partition every other feature's range stably (left ids first), without branches
    const int mid = best.pos + 1;
    {
      const int* ord = d.order.data() + static_cast<std::size_t>(best.feature) * m;
      for (int i = cur.b; i < mid; ++i) goes_left[ord[i]] = 1;
      for (int i = mid; i < cur.e; ++i) goes_left[ord[i]] = 0;
    }
    for (int f = 0; f < p; ++f) {
      if (f == best.feature) continue;
      int* ord = d.order.data() + static_cast<std::size_t>(f) * m;
      int write = cur.b, n_right = 0;
      for (int i = cur.b; i < cur.e; ++i) {
        const int id = ord[i];
        const int to_left = goes_left[id];
        ord[write] = id;  // write <= i: never ahead of the read
        right_buffer[n_right] = id;
        write += to_left;
        n_right += 1 - to_left;
      }
      assert(write == mid);
      std::copy(right_buffer.begin(), right_buffer.begin() + n_right, ord + mid);
    }

    // Out-of-bag samples of the node: left ones first (order within a side is irrelevant)
    int oob_mid = cur.ob;
    if (cur.oe > cur.ob) {
      const double* xf = data.X + static_cast<std::size_t>(best.feature) * n;
      int n_right = 0;
      for (int j = cur.ob; j < cur.oe; ++j) {
        const int id = oob_ids[j];
        const int to_right = xf[id] > best.threshold ? 1 : 0;
        oob_ids[oob_mid] = id;
        right_buffer[n_right] = id;
        oob_mid += 1 - to_right;
        n_right += to_right;
      }
      std::copy(right_buffer.begin(), right_buffer.begin() + n_right, oob_ids.begin() + oob_mid);
    }

    // Children stored next to each other: left = child, right = child + 1
    const int left = static_cast<int>(nodes.size() - base);
    nodes.push_back(Node{0.0, -1, 0});
    nodes.push_back(Node{0.0, -1, 0});
    Node& nd = nodes[base + cur.node];
    nd.value = best.threshold;
    nd.feature = best.feature;
    nd.child = left;
    if (breadth_first) {
      pending.push_back({left, cur.b, mid, cur.depth + 1, cur.ob, oob_mid});
      pending.push_back({left + 1, mid, cur.e, cur.depth + 1, oob_mid, cur.oe});
    } else {
      pending.push_back({left + 1, mid, cur.e, cur.depth + 1, oob_mid, cur.oe});
      pending.push_back({left, cur.b, mid, cur.depth + 1, cur.ob, oob_mid});
    }
  }
  tree.node_end = nodes.size();
  tree.leaf_end = arena.leaf_values.size();
  // Out-of-bag predictions (in sample order) from the leaves the samples reached
  if (track_oob) {
    const Node* tree_nodes = nodes.data() + base;
    tree.oob_values.reserve(static_cast<std::size_t>(n_oob) * k);
    for (int i = 0; i < n; ++i) {
      if (count[i] > 0) continue;
      const Node& leaf = tree_nodes[oob_leaf[i]];
      if (k == 1) tree.oob_values.push_back(leaf.value);
      else
        for (int o = 0; o < k; ++o) tree.oob_values.push_back(arena.leaf_values[leaf.child + o]);
    }
  }
  return tree;
}

}  // namespace

GrownTree grow_tree(const TrainingData& data, const ForestSettings& settings, std::uint64_t seed, Workspace& ws,
                    TreeArena& arena) {
  switch (data.k) {
    case 1: return grow<1>(data, settings, seed, ws, arena);
    case 2: return grow<2>(data, settings, seed, ws, arena);
    case 3: return grow<3>(data, settings, seed, ws, arena);
    default: return grow<0>(data, settings, seed, ws, arena);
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
