// Prediction: lockstep descent of blocks of trees over a branch-free node layout, exact
// fixed-point sums of the leaf values, and the prediction table for forests over few
// inputs (see forest.hpp). The spread on the tree path uses Welford's update.
#include <omp.h>

#include <algorithm>
#include <bit>
#include <cassert>
#include <cstdint>
#include <cmath>
#include <limits>

#include "drilos/base/error.hpp"
#include "drilos/ml/forest.hpp"
#include "huge_pages.hpp"

namespace drilos::ml {
namespace {

constexpr int kBlock = 8;       // trees descended in lockstep
constexpr int kFixedBits = 100;  // span of leaf values allowed in the exact sums
using detail::Fixed;

// Exact sum (in units of 2^unit) -> double: one rounding, then the exact power-of-2 scaling.
inline double fixed_to_double(Fixed sum, double unit) { return static_cast<double>(sum) * unit; }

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

// 1 / c for c = 0 .. n (entry 0 unused).
const std::vector<double>& reciprocals(int n) {
  static thread_local std::vector<double> inv;
  if (static_cast<int>(inv.size()) <= n) {
    inv.resize(static_cast<std::size_t>(n) + 1);
    inv[0] = 0.0;
    for (int c = 1; c <= n; ++c) inv[c] = 1.0 / c;
  }
  return inv;
}

// Welford step with the running sum S: prev = S/(c−1), S += v, M2 += (v − prev)(v − S/c).
inline void welford(double& sum, double& m2, double v, int count, const double* inv) {
  const double prev = count > 1 ? sum * inv[count - 1] : 0.0;
  sum += v;
  m2 += (v - prev) * (v - sum * inv[count]);
}

}  // namespace

void Forest::prepare() {
  const int n_groups = static_cast<int>(group_tree_begin_.size()) - 1;
  const int k = values_per_leaf_;
  const int q = n_outputs_;

  // Fixed-point unit per output: 2^(lowest mantissa bit of any of its leaf values)
  std::vector<int> e_high(static_cast<std::size_t>(q), std::numeric_limits<int>::min());
  std::vector<int> e_low(static_cast<std::size_t>(q), std::numeric_limits<int>::max());
  const auto scan = [&](double v, int o) {
    if (v == 0.0) return;
    // e with |v| < 2^e (frexp's exponent; read from the bits for normal numbers)
    const auto biased = static_cast<int>((std::bit_cast<std::uint64_t>(v) >> 52) & 0x7ff);
    int e = biased - 1022;
    if (biased == 0) std::frexp(v, &e);  // subnormal
    // Lowest bit >= 2^(e − 53)
    e_high[o] = std::max(e_high[o], e);
    e_low[o] = std::min(e_low[o], e - 53);
  };
  if (k == 1) {
    for (int g = 0; g < n_groups; ++g)
      for (std::int64_t j = tree_begin_[group_tree_begin_[g]]; j < tree_begin_[group_tree_begin_[g + 1]]; ++j)
        if (nodes_[j].feature < 0) scan(nodes_[j].value, g);
  } else {
    for (std::size_t i = 0; i < leaf_values_.size(); ++i) scan(leaf_values_[i], static_cast<int>(i % k));
  }
  exact_sums_ = true;
  unit_exp_.assign(static_cast<std::size_t>(q), 0);
  unit_scale_.assign(static_cast<std::size_t>(q), 1.0);
  for (int o = 0; o < q; ++o) {
    if (e_high[o] == std::numeric_limits<int>::min()) continue;  // all zero
    unit_exp_[o] = e_low[o];
    unit_scale_[o] = std::ldexp(1.0, e_low[o]);
    if (e_high[o] - e_low[o] > kFixedBits || e_low[o] < -1000) exact_sums_ = false;
  }
  // Exact integer multiple of 2^unit: scaling by a power of 2 is exact here (unit >= −1000,
  // results below 2^101), and integers below 2^63 convert through int64 (same value)
  std::vector<double> inv_unit(static_cast<std::size_t>(q));
  for (int o = 0; o < q; ++o) inv_unit[o] = std::ldexp(1.0, -unit_exp_[o]);
  const auto to_fixed = [&](double v, int o) {
    const double scaled = v * inv_unit[o];
    if (std::abs(scaled) < 0x1p63) return static_cast<Fixed>(static_cast<std::int64_t>(scaled));
    return static_cast<Fixed>(scaled);
  };

  // Descent layout: breadth-first per tree, self-looping leaves
  // (the per-node arrays are appended in node order, not zero-filled first: one pass over
  // memory that is fresh and costly to touch on virtual machines)
  detail::clear_and_reserve_huge(walk_nodes_, nodes_.size());
  walk_leaf_value_.clear();
  walk_leaf_offset_.clear();
  leaf_fixed_.clear();
  if (k == 1) {
    detail::clear_and_reserve_huge(walk_leaf_value_, nodes_.size());
    if (exact_sums_) detail::clear_and_reserve_huge(leaf_fixed_, nodes_.size());
  } else {
    detail::clear_and_reserve_huge(walk_leaf_offset_, nodes_.size());
    if (exact_sums_) detail::clear_and_reserve_huge(leaf_fixed_, leaf_values_.size());
    if (exact_sums_)
      for (std::size_t i = 0; i < leaf_values_.size(); ++i)
        leaf_fixed_.push_back(to_fixed(leaf_values_[i], static_cast<int>(i % k)));
  }
  std::vector<std::int32_t> order;
  std::vector<std::int32_t> new_index;
  for (int g = 0; g < n_groups; ++g)
    for (int t = group_tree_begin_[g]; t < group_tree_begin_[g + 1]; ++t) {
      const Node* tree = nodes_.data() + tree_begin_[t];
      const auto size = static_cast<std::int32_t>(tree_begin_[t + 1] - tree_begin_[t]);
      // Already breadth-first (as the tree builder numbers the nodes when every feature is
      // tried): the children of the j-th internal node in node order are 2j + 1, 2j + 2
      bool breadth_first = true;
      for (std::int32_t i = 0, next = 1; i < size; ++i)
        if (tree[i].feature >= 0) {
          breadth_first = breadth_first && tree[i].child == next;
          next += 2;
        }
      if (breadth_first) {
        assert(static_cast<std::int64_t>(walk_nodes_.size()) == tree_begin_[t]);  // node order
        for (std::int32_t i = 0; i < size; ++i) {
          const Node& nd = tree[i];
          const bool leaf = nd.feature < 0;
          walk_nodes_.push_back(leaf ? Node{std::numeric_limits<double>::infinity(), 0, i} : nd);
          if (k == 1) {
            walk_leaf_value_.push_back(leaf ? nd.value : 0.0);
            if (exact_sums_) leaf_fixed_.push_back(leaf ? to_fixed(nd.value, g) : Fixed{0});
          } else {
            walk_leaf_offset_.push_back(leaf ? nd.child : 0);
          }
        }
        continue;
      }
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
      assert(static_cast<std::int64_t>(walk_nodes_.size()) == tree_begin_[t]);  // node order
      for (std::int32_t i = 0; i < size; ++i) {
        const Node& nd = tree[order[i]];
        const bool leaf = nd.feature < 0;
        if (leaf) walk_nodes_.push_back(Node{std::numeric_limits<double>::infinity(), 0, i});
        else walk_nodes_.push_back(Node{nd.value, nd.feature, new_index[nd.child]});
        if (k == 1) {
          walk_leaf_value_.push_back(leaf ? nd.value : 0.0);
          if (exact_sums_) leaf_fixed_.push_back(leaf ? to_fixed(nd.value, g) : Fixed{0});
        } else {
          walk_leaf_offset_.push_back(leaf ? nd.child : 0);
        }
      }
    }
  table_ = std::make_shared<TableState>();
}

void Forest::set_table_max_bytes(std::size_t max_bytes) {
  settings_.table_max_bytes = max_bytes;
  table_ = std::make_shared<TableState>();
}

const std::vector<Forest::Table>& Forest::tables() const {
  TableState& st = *table_;
  std::call_once(st.once, [&] {
    st.tables = build_table();
    st.ready.store(true, std::memory_order_release);
  });
  return st.tables;
}

void Forest::predict_trees(const double* x, double* y) const {
  const int n_groups = static_cast<int>(group_tree_begin_.size()) - 1;
  const Node* walk = walk_nodes_.data();
  const std::int64_t* begin = tree_begin_.data();
  if (values_per_leaf_ == 1) {
    // One forest per output: one value per leaf
    for (int g = 0; g < n_groups; ++g) {
      const int t0 = group_tree_begin_[g], t1 = group_tree_begin_[g + 1];
      if (exact_sums_) {
        Fixed sum = 0;
        for_each_leaf(walk, begin, t0, t1, x, [&](std::int64_t leaf) { sum += leaf_fixed_[leaf]; });
        y[g] = fixed_to_double(sum, unit_scale_[g]) / (t1 - t0);
      } else {
        double sum = 0.0;
        for_each_leaf(walk, begin, t0, t1, x, [&](std::int64_t leaf) { sum += walk_leaf_value_[leaf]; });
        y[g] = sum / (t1 - t0);
      }
    }
    return;
  }
  // One joint forest: q values per leaf
  const int q = n_outputs_;
  const int n_trees = group_tree_begin_[1];
  if (exact_sums_) {
    Fixed sum[16] = {};
    if (q <= 16) {
      for_each_leaf(walk, begin, 0, n_trees, x, [&](std::int64_t leaf) {
        const Fixed* v = leaf_fixed_.data() + walk_leaf_offset_[leaf];
        for (int o = 0; o < q; ++o) sum[o] += v[o];
      });
      for (int o = 0; o < q; ++o) y[o] = fixed_to_double(sum[o], unit_scale_[o]) / n_trees;
      return;
    }
    // More than 16 outputs: one output at a time (no allocation)
    for (int o = 0; o < q; ++o) {
      Fixed s = 0;
      for_each_leaf(walk, begin, 0, n_trees, x,
                    [&](std::int64_t leaf) { s += leaf_fixed_[walk_leaf_offset_[leaf] + o]; });
      y[o] = fixed_to_double(s, unit_scale_[o]) / n_trees;
    }
    return;
  }
  for (int o = 0; o < q; ++o) y[o] = 0.0;
  for_each_leaf(walk, begin, 0, n_trees, x, [&](std::int64_t leaf) {
    const double* v = leaf_values_.data() + walk_leaf_offset_[leaf];
    for (int o = 0; o < q; ++o) y[o] += v[o];
  });
  for (int o = 0; o < q; ++o) y[o] /= n_trees;
}

void Forest::predict_spread_trees(const double* x, double* mean, double* sd) const {
  // Spread by Welford's update over the trees; mean as predict_trees (same bits)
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
    for (int o = o0; o < o1; ++o) sd[o] = std::sqrt(std::max(0.0, sd[o] * inv[t1 - t0]));
  }
  predict_trees(x, mean);
}

std::size_t Forest::table_bytes() const {
  std::size_t b = 0;
  for (const auto& t : tables()) b += (t.mean.size() + t.sd.size() + t.cuts.size()) * sizeof(double);
  return b;
}

namespace {

// Number of entries of sorted[0..n) below x (branch-free lower bound; NaN gives 0).
inline std::int64_t count_below(const double* sorted, std::int64_t n, double x) {
  if (n == 0) return 0;
  const double* base = sorted;
  while (n > 1) {
    const std::int64_t half = n / 2;
    base = base[half - 1] < x ? base + half : base;
    n -= half;
  }
  return (base - sorted) + (*base < x ? 1 : 0);
}

}  // namespace

std::vector<Forest::Table> Forest::build_table() const {
  std::vector<Table> tables_;
  const int p = n_inputs_;
  if (settings_.table_max_bytes == 0 || nodes_.empty() || p > 16 || values_per_leaf_ > 16 || !exact_sums_)
    return tables_;
  const int n_groups = static_cast<int>(group_tree_begin_.size()) - 1;
  const int k = values_per_leaf_;

  const auto budget = static_cast<double>(settings_.table_max_bytes);
  // Quick refusal: the first tree's distinct thresholds are a lower bound of the grid
  {
    std::vector<std::vector<double>> first(static_cast<std::size_t>(p));
    for (std::int64_t j = tree_begin_[0]; j < tree_begin_[1]; ++j)
      if (nodes_[j].feature >= 0) first[nodes_[j].feature].push_back(nodes_[j].value);
    double cells = 1.0;
    for (auto& c : first) {
      std::sort(c.begin(), c.end());
      cells *= static_cast<double>(std::unique(c.begin(), c.end()) - c.begin() + 1);
    }
    if (3.0 * cells * k * sizeof(double) > budget) return tables_;
  }
  // Grid of each group: distinct thresholds per input; cell c_f is (cut[c_f − 1], cut[c_f]]
  std::vector<std::vector<std::vector<double>>> cut(static_cast<std::size_t>(n_groups));
  double mean_bytes = 0.0;
  for (int g = 0; g < n_groups; ++g) {
    cut[g].resize(static_cast<std::size_t>(p));
    for (std::int64_t j = tree_begin_[group_tree_begin_[g]]; j < tree_begin_[group_tree_begin_[g + 1]]; ++j)
      if (nodes_[j].feature >= 0) cut[g][nodes_[j].feature].push_back(nodes_[j].value);
    double cells = 1.0;
    for (auto& c : cut[g]) {
      std::sort(c.begin(), c.end());
      c.erase(std::unique(c.begin(), c.end()), c.end());
      cells *= static_cast<double>(c.size() + 1);
    }
    mean_bytes += cells * k * sizeof(double);
    // Exact corner sums need 2^p * leaves * 2^100 < 2^127
    double leaves = 0.0;
    for (std::int64_t j = tree_begin_[group_tree_begin_[g]]; j < tree_begin_[group_tree_begin_[g + 1]]; ++j)
      leaves += nodes_[j].feature < 0 ? 1.0 : 0.0;
    if (std::ldexp(leaves, p) >= 0x1.0p26) return tables_;
  }
  // Memory while building: final means (8 B), exact sums (16 B), spreads (8 B) per value
  if (3.0 * mean_bytes > budget) return tables_;
  const bool with_sd = 4.0 * mean_bytes <= budget;

  tables_.resize(static_cast<std::size_t>(n_groups));
  const int n_threads = settings_.n_threads > 0 ? settings_.n_threads : omp_get_max_threads();
  for (int g = 0; g < n_groups; ++g) {
    Table& T = tables_[g];
    T.cut_begin.push_back(0);
    for (const auto& c : cut[g]) {
      T.cuts.insert(T.cuts.end(), c.begin(), c.end());
      T.cut_begin.push_back(static_cast<std::int64_t>(T.cuts.size()));
    }
    std::vector<std::int64_t> dim(static_cast<std::size_t>(p));
    for (int f = 0; f < p; ++f) dim[f] = static_cast<std::int64_t>(cut[g][f].size() + 1);
    T.stride.assign(static_cast<std::size_t>(p), 1);
    for (int f = p - 2; f >= 0; --f) T.stride[f] = T.stride[f + 1] * dim[f + 1];
    const std::int64_t n_cells = T.stride[0] * dim[0];
    std::vector<Fixed> sum(static_cast<std::size_t>(n_cells * k), 0);
    if (with_sd) T.sd.assign(static_cast<std::size_t>(n_cells * k), 0.0);
    const int o0 = k == 1 ? g : 0;

    // Difference array: each leaf adds ±v (and ±v²) at the corners of its cell box
    const int t0 = group_tree_begin_[g], t1 = group_tree_begin_[g + 1];
    const int w = 1 + 2 * p;  // stack entry: node, lo[p], hi[p] (cell range [lo, hi))
    std::vector<std::int32_t> stack, box(static_cast<std::size_t>(w));
    for (int t = t0; t < t1; ++t) {
      const Node* tree = nodes_.data() + tree_begin_[t];
      stack.assign(static_cast<std::size_t>(w), 0);
      for (int f = 0; f < p; ++f) stack[1 + p + f] = static_cast<std::int32_t>(dim[f]);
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
              std::lower_bound(cut[g][f].begin(), cut[g][f].end(), nd.value) - cut[g][f].begin());
          const std::int32_t lo_f = lo[f], hi_f = hi[f];
          if (std::max(lo_f, j + 1) < hi_f) {
            box[0] = nd.child + 1;
            lo[f] = std::max(lo_f, j + 1);
            stack.insert(stack.end(), box.begin(), box.end());
            lo[f] = lo_f;
          }
          if (lo_f < std::min(hi_f, j + 1)) {
            box[0] = nd.child;
            hi[f] = std::min(hi_f, j + 1);
            stack.insert(stack.end(), box.begin(), box.end());
          }
          continue;
        }
        const double* v = k == 1 ? &nd.value : leaf_values_.data() + nd.child;
        Fixed vf[16];
        for (int o = 0; o < k && o < 16; ++o)
          vf[o] = static_cast<Fixed>(std::ldexp(v[o], -unit_exp_[o0 + o]));
        for (int corner = 0; corner < (1 << p); ++corner) {
          std::int64_t c = 0;
          bool inside = true, negative = false;
          for (int f = 0; f < p; ++f) {
            const bool upper = (corner >> f) & 1;
            const std::int32_t cf = upper ? hi[f] : lo[f];
            if (cf == dim[f]) inside = false;  // beyond the grid: never summed
            c += cf * T.stride[f];
            negative ^= upper;
          }
          if (!inside) continue;
          for (int o = 0; o < k; ++o) {
            sum[c * k + o] += negative ? -vf[o] : vf[o];
            if (with_sd) T.sd[c * k + o] += negative ? -v[o] * v[o] : v[o] * v[o];
          }
        }
      }
    }

    // Prefix sums along each input (exact for the means; lines in order for the spreads)
    const auto prefix = [&](auto* a) {
      for (int f = 0; f < p; ++f) {
        const std::int64_t inner = T.stride[f] * k, outer = n_cells / (dim[f] * T.stride[f]);
#pragma omp parallel for schedule(static) num_threads(n_threads) if (outer > 1)
        for (std::int64_t b = 0; b < outer; ++b) {
          auto* line = a + b * dim[f] * inner;
          for (std::int64_t cf = 1; cf < dim[f]; ++cf)
            for (std::int64_t i = 0; i < inner; ++i) line[cf * inner + i] += line[(cf - 1) * inner + i];
        }
      }
    };
    prefix(sum.data());
    if (with_sd) prefix(T.sd.data());
    // Mean = (exact Σv rounded once) / n, as the descent; sd = sqrt(E[v²] − mean²)
    const double n_trees = t1 - t0;
    T.mean.resize(static_cast<std::size_t>(n_cells * k));
#pragma omp parallel for schedule(static) num_threads(n_threads)
    for (std::int64_t c = 0; c < n_cells; ++c)
      for (int o = 0; o < k; ++o) {
        const std::int64_t i = c * k + o;
        T.mean[i] = fixed_to_double(sum[i], unit_scale_[o0 + o]) / n_trees;
        if (with_sd) T.sd[i] = std::sqrt(std::max(0.0, T.sd[i] / n_trees - T.mean[i] * T.mean[i]));
      }
  }
  return tables_;
}

// Cell of x in a prediction table: per input, the number of thresholds below x[f].
std::int64_t Forest::table_cell(const Table& T, const double* x) const {
  std::int64_t c = 0;
  for (int f = 0; f < n_inputs_; ++f)
    c += count_below(T.cuts.data() + T.cut_begin[f], T.cut_begin[f + 1] - T.cut_begin[f], x[f]) * T.stride[f];
  return c;
}

void Forest::predict(const double* x, double* y) const {
  const std::vector<Table>& tables_ = tables();
  if (tables_.empty()) {
    predict_trees(x, y);
    return;
  }
  // Per forest group: cell of x (per input, the number of thresholds below x[f]), then read
  const int k = values_per_leaf_;
  for (std::size_t g = 0; g < tables_.size(); ++g) {
    const Table& T = tables_[g];
    const std::int64_t c = table_cell(T, x);
    const double* m = T.mean.data() + c * k;
    for (int o = 0; o < k; ++o) y[g * k + o] = m[o];
  }
}

void Forest::predict_spread(const double* x, double* mean, double* sd) const {
  const std::vector<Table>& tables_ = tables();
  if (tables_.empty() || tables_.front().sd.empty()) {
    predict_spread_trees(x, mean, sd);
    return;
  }
  const int k = values_per_leaf_;
  for (std::size_t g = 0; g < tables_.size(); ++g) {
    const Table& T = tables_[g];
    const std::int64_t c = table_cell(T, x);
    for (int o = 0; o < k; ++o) {
      mean[g * k + o] = T.mean[c * k + o];
      sd[g * k + o] = T.sd[c * k + o];
    }
  }
}

}  // namespace drilos::ml
