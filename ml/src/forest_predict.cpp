// Prediction: lockstep descent of blocks of trees over a branch-free node layout, and the
// exact prediction table for forests over few inputs.
//
// Both paths sum the per-tree values in tree order with the same operations, so they give
// the same bits (the library is compiled with -ffp-contract=off). The spread uses Welford's
// update with reciprocals of the tree count taken from one shared table.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "drilos/base/error.hpp"
#include "drilos/ml/forest.hpp"

namespace drilos::ml {
namespace {

constexpr int kBlock = 8;  // trees descended in lockstep

// Visits the leaf (global walk-node index) of every tree in [t0, t1) for x, in tree order.
template <class Visit>
inline void for_each_leaf(const Node* walk, const std::int64_t* begin, int t0, int t1, const double* x,
                          Visit&& visit) {
  int t = t0;
  for (; t + kBlock <= t1; t += kBlock) {
    const Node* root[kBlock];
    std::int32_t idx[kBlock];
    for (int b = 0; b < kBlock; ++b) {
      root[b] = walk + begin[t + b];
      idx[b] = 0;
    }
    // One level per sweep for all trees of the block; leaves loop onto themselves
    bool moving = true;
    while (moving) {
      moving = false;
      for (int b = 0; b < kBlock; ++b) {
        const Node& nd = root[b][idx[b]];
        const std::int32_t next = nd.child + (x[nd.feature] > nd.value ? 1 : 0);
        moving |= next != idx[b];
        idx[b] = next;
      }
    }
    for (int b = 0; b < kBlock; ++b) visit(begin[t + b] + idx[b]);
  }
  for (; t < t1; ++t) {
    const Node* root = walk + begin[t];
    std::int32_t i = 0;
    while (true) {
      const Node& nd = root[i];
      const std::int32_t next = nd.child + (x[nd.feature] > nd.value ? 1 : 0);
      if (next == i) break;
      i = next;
    }
    visit(begin[t] + i);
  }
}

// 1 / c for c = 0 .. n (entry 0 unused), shared by the tree and table paths.
const std::vector<double>& reciprocals(int n) {
  static thread_local std::vector<double> inv;
  if (static_cast<int>(inv.size()) <= n) {
    inv.resize(static_cast<std::size_t>(n) + 1);
    inv[0] = 0.0;
    for (int c = 1; c <= n; ++c) inv[c] = 1.0 / c;
  }
  return inv;
}

// Welford step with the running sum S (so the mean stays Σv / n exactly as in predict):
// prev = S/(c−1), S += v, M2 += (v − prev)(v − S/c).
inline void welford(double& sum, double& m2, double v, int count, const double* inv) {
  const double prev = count > 1 ? sum * inv[count - 1] : 0.0;
  sum += v;
  m2 += (v - prev) * (v - sum * inv[count]);
}

}  // namespace

void Forest::prepare() {
  // Descent layout: breadth-first per tree, self-looping leaves
  const int n_trees = static_cast<int>(tree_begin_.size()) - 1;
  const int k = values_per_leaf_;
  walk_nodes_.assign(nodes_.size(), Node{});
  if (k == 1) walk_leaf_value_.assign(nodes_.size(), 0.0);
  else walk_leaf_offset_.assign(nodes_.size(), 0);
  std::vector<std::int32_t> order;
  std::vector<std::int32_t> new_index;
  for (int t = 0; t < n_trees; ++t) {
    const Node* tree = nodes_.data() + tree_begin_[t];
    const auto size = static_cast<std::int32_t>(tree_begin_[t + 1] - tree_begin_[t]);
    order.assign(1, 0);
    new_index.assign(static_cast<std::size_t>(size), 0);
    for (std::size_t head = 0; head < order.size(); ++head) {
      const Node& nd = tree[order[head]];
      if (nd.feature < 0) continue;
      new_index[nd.child] = static_cast<std::int32_t>(order.size());
      order.push_back(nd.child);
      new_index[nd.child + 1] = static_cast<std::int32_t>(order.size());
      order.push_back(nd.child + 1);
    }
    Node* out = walk_nodes_.data() + tree_begin_[t];
    for (std::int32_t i = 0; i < size; ++i) {
      const Node& nd = tree[order[i]];
      const std::int64_t g = tree_begin_[t] + i;
      if (nd.feature >= 0) {
        out[i] = Node{nd.value, nd.feature, new_index[nd.child]};
      } else {
        out[i] = Node{std::numeric_limits<double>::infinity(), 0, i};
        if (k == 1) walk_leaf_value_[g] = nd.value;
        else walk_leaf_offset_[g] = nd.child;
      }
    }
  }
  build_table();
}

void Forest::set_table_max_bytes(std::size_t max_bytes) {
  settings_.table_max_bytes = max_bytes;
  build_table();
}

void Forest::predict_trees(const double* x, double* y) const {
  const int n_groups = static_cast<int>(group_tree_begin_.size()) - 1;
  if (values_per_leaf_ == 1) {
    // One forest per output: one value per leaf
    for (int g = 0; g < n_groups; ++g) {
      const int t0 = group_tree_begin_[g], t1 = group_tree_begin_[g + 1];
      double sum = 0.0;
      for_each_leaf(walk_nodes_.data(), tree_begin_.data(), t0, t1, x,
                    [&](std::int64_t leaf) { sum += walk_leaf_value_[leaf]; });
      y[g] = sum / (t1 - t0);
    }
    return;
  }
  // One joint forest: q values per leaf
  const int q = n_outputs_;
  const int n_trees = group_tree_begin_[1];
  for (int o = 0; o < q; ++o) y[o] = 0.0;
  for_each_leaf(walk_nodes_.data(), tree_begin_.data(), 0, n_trees, x, [&](std::int64_t leaf) {
    const double* v = leaf_values_.data() + walk_leaf_offset_[leaf];
    for (int o = 0; o < q; ++o) y[o] += v[o];
  });
  for (int o = 0; o < q; ++o) y[o] /= n_trees;
}

void Forest::predict_spread_trees(const double* x, double* mean, double* sd) const {
  const int q = n_outputs_;
  const int n_groups = static_cast<int>(group_tree_begin_.size()) - 1;
  for (int o = 0; o < q; ++o) mean[o] = sd[o] = 0.0;
  for (int g = 0; g < n_groups; ++g) {
    const int t0 = group_tree_begin_[g], t1 = group_tree_begin_[g + 1];
    const double* inv = reciprocals(t1 - t0).data();
    int count = 0;
    if (values_per_leaf_ == 1) {
      for_each_leaf(walk_nodes_.data(), tree_begin_.data(), t0, t1, x, [&](std::int64_t leaf) {
        welford(mean[g], sd[g], walk_leaf_value_[leaf], ++count, inv);
      });
    } else {
      for_each_leaf(walk_nodes_.data(), tree_begin_.data(), t0, t1, x, [&](std::int64_t leaf) {
        const double* v = leaf_values_.data() + walk_leaf_offset_[leaf];
        ++count;
        for (int o = 0; o < q; ++o) welford(mean[o], sd[o], v[o], count, inv);
      });
    }
    const int o0 = values_per_leaf_ == 1 ? g : 0, o1 = values_per_leaf_ == 1 ? g + 1 : q;
    for (int o = o0; o < o1; ++o) {
      mean[o] /= (t1 - t0);
      sd[o] = std::sqrt(std::max(0.0, sd[o] * inv[t1 - t0]));
    }
  }
}

void Forest::build_table() {
  cuts_.clear();
  cut_begin_.clear();
  cell_stride_.clear();
  table_mean_.clear();
  table_sd_.clear();
  const int p = n_inputs_, q = n_outputs_;
  if (settings_.table_max_bytes == 0 || nodes_.empty()) return;

  // Distinct thresholds per input; cell c_f of input f is (cut[c_f − 1], cut[c_f]]
  std::vector<std::vector<double>> cut(static_cast<std::size_t>(p));
  for (const Node& nd : nodes_)
    if (nd.feature >= 0) cut[nd.feature].push_back(nd.value);
  double cells = 1.0;
  for (auto& c : cut) {
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
    cells *= static_cast<double>(c.size() + 1);
  }
  if (cells * q * 2.0 * sizeof(double) > static_cast<double>(settings_.table_max_bytes)) return;
  const auto n_cells = static_cast<std::int64_t>(cells);
  cut_begin_.push_back(0);
  for (const auto& c : cut) {
    cuts_.insert(cuts_.end(), c.begin(), c.end());
    cut_begin_.push_back(static_cast<std::int64_t>(cuts_.size()));
  }
  cell_stride_.assign(static_cast<std::size_t>(p), 1);
  for (int f = p - 2; f >= 0; --f)
    cell_stride_[f] = cell_stride_[f + 1] * static_cast<std::int64_t>(cut[f + 1].size() + 1);

  table_mean_.assign(static_cast<std::size_t>(n_cells) * q, 0.0);
  table_sd_.assign(static_cast<std::size_t>(n_cells) * q, 0.0);
  const int n_groups = static_cast<int>(group_tree_begin_.size()) - 1;
  const int k = values_per_leaf_;
  const auto dim0 = static_cast<std::int32_t>(cut[0].size() + 1);

  // Every tree adds its leaf values to the cells of each leaf's box, trees in order.
  // Threads own slabs of the first input's cells, so each cell is updated in tree order.
  const int n_threads = settings_.n_threads > 0 ? settings_.n_threads : omp_get_max_threads();
  const int n_slabs = std::min<int>(dim0, 4 * n_threads);
#pragma omp parallel for schedule(dynamic, 1) num_threads(n_threads)
  for (int slab = 0; slab < n_slabs; ++slab) {
    const auto s_lo = static_cast<std::int32_t>(static_cast<std::int64_t>(dim0) * slab / n_slabs);
    const auto s_hi = static_cast<std::int32_t>(static_cast<std::int64_t>(dim0) * (slab + 1) / n_slabs);
    // Stack of boxes, flat: node, lo[p], hi[p] (cell index range [lo, hi) per input)
    const int w = 1 + 2 * p;
    std::vector<std::int32_t> stack, box(static_cast<std::size_t>(w)), cell(static_cast<std::size_t>(p));
    for (int g = 0; g < n_groups; ++g) {
      const int t0 = group_tree_begin_[g], t1 = group_tree_begin_[g + 1];
      const double* inv = reciprocals(t1 - t0).data();
      const int o0 = k == 1 ? g : 0;
      for (int t = t0; t < t1; ++t) {
        const int count = t - t0 + 1;
        const Node* tree = nodes_.data() + tree_begin_[t];
        stack.assign(static_cast<std::size_t>(w), 0);
        for (int f = 0; f < p; ++f) stack[1 + p + f] = static_cast<std::int32_t>(cut[f].size() + 1);
        stack[1] = s_lo;
        stack[1 + p] = s_hi;
        while (!stack.empty()) {
          std::copy(stack.end() - w, stack.end(), box.begin());
          stack.resize(stack.size() - w);
          std::int32_t* lo = box.data() + 1;
          std::int32_t* hi = box.data() + 1 + p;
          const Node& nd = tree[box[0]];
          if (nd.feature >= 0) {
            // Split at cut j: left keeps cells <= j, right cells > j
            const int f = nd.feature;
            const auto j = static_cast<std::int32_t>(
                std::lower_bound(cut[f].begin(), cut[f].end(), nd.value) - cut[f].begin());
            const std::int32_t lo_f = lo[f], hi_f = hi[f];
            if (std::max(lo_f, j + 1) < hi_f) {  // right child
              box[0] = nd.child + 1;
              lo[f] = std::max(lo_f, j + 1);
              stack.insert(stack.end(), box.begin(), box.end());
              lo[f] = lo_f;
            }
            if (lo_f < std::min(hi_f, j + 1)) {  // left child
              box[0] = nd.child;
              hi[f] = std::min(hi_f, j + 1);
              stack.insert(stack.end(), box.begin(), box.end());
            }
            continue;
          }
          // Leaf: Welford update of every cell in the box (odometer over the inputs)
          const double* v = k == 1 ? &nd.value : leaf_values_.data() + nd.child;
          std::copy(lo, lo + p, cell.begin());
          while (true) {
            std::int64_t c = 0;
            for (int f = 0; f < p; ++f) c += cell[f] * cell_stride_[f];
            double* m = table_mean_.data() + c * q + o0;
            double* s = table_sd_.data() + c * q + o0;
            for (int o = 0; o < k; ++o) welford(m[o], s[o], v[o], count, inv);
            int f = p - 1;
            while (f >= 0 && ++cell[f] == hi[f]) {
              cell[f] = lo[f];
              --f;
            }
            if (f < 0) break;
          }
        }
      }
      // Final mean and standard deviation of this group's outputs in the slab's cells
      for (std::int64_t c = s_lo * cell_stride_[0]; c < s_hi * cell_stride_[0]; ++c)
        for (int o = o0; o < o0 + k; ++o) {
          table_mean_[c * q + o] /= (t1 - t0);
          table_sd_[c * q + o] = std::sqrt(std::max(0.0, table_sd_[c * q + o] * inv[t1 - t0]));
        }
    }
  }
}

void Forest::predict(const double* x, double* y) const {
  if (table_mean_.empty()) {
    predict_trees(x, y);
    return;
  }
  // Cell of x: per input, the number of thresholds below x[f] (x == cut goes left)
  std::int64_t c = 0;
  for (int f = 0; f < n_inputs_; ++f) {
    const double* b = cuts_.data() + cut_begin_[f];
    const double* e = cuts_.data() + cut_begin_[f + 1];
    c += (std::lower_bound(b, e, x[f]) - b) * cell_stride_[f];
  }
  const double* m = table_mean_.data() + c * n_outputs_;
  for (int o = 0; o < n_outputs_; ++o) y[o] = m[o];
}

void Forest::predict_spread(const double* x, double* mean, double* sd) const {
  if (table_mean_.empty()) {
    predict_spread_trees(x, mean, sd);
    return;
  }
  std::int64_t c = 0;
  for (int f = 0; f < n_inputs_; ++f) {
    const double* b = cuts_.data() + cut_begin_[f];
    const double* e = cuts_.data() + cut_begin_[f + 1];
    c += (std::lower_bound(b, e, x[f]) - b) * cell_stride_[f];
  }
  for (int o = 0; o < n_outputs_; ++o) {
    mean[o] = table_mean_[c * n_outputs_ + o];
    sd[o] = table_sd_[c * n_outputs_ + o];
  }
}

}  // namespace drilos::ml
