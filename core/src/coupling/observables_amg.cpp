// Smoothed-aggregation AMG preconditioned conjugate gradients (see observables_amg.hpp).
#include "coupling/observables_amg.hpp"

#include <algorithm>
#include <cmath>

namespace drilos::core::detail {

namespace {

using SpMat = AmgPcg::SpMat;

// Greedy aggregation along strong connections (Vaněk et al. 1996, three passes).
// Returns the number of aggregates; agg[i] is the aggregate of unknown i.
int aggregate(const SpMat& a, double theta, std::vector<int>& agg) {
  const int n = static_cast<int>(a.rows());
  const Eigen::VectorXd d = a.diagonal();
  auto strong = [&](int i, int j, double v) {
    return i != j && std::abs(v) >= theta * std::sqrt(d[i] * d[j]);
  };
  agg.assign(static_cast<std::size_t>(n), -1);
  int n_agg = 0;
  // Pass 1: a node whose strong neighbours are all free seeds an aggregate with them
  for (int i = 0; i < n; ++i) {
    if (agg[static_cast<std::size_t>(i)] >= 0) continue;
    bool free = true, any = false;
    for (SpMat::InnerIterator it(a, i); it; ++it) {
      const int j = static_cast<int>(it.row());
      if (!strong(i, j, it.value())) continue;
      any = true;
      if (agg[static_cast<std::size_t>(j)] >= 0) {
        free = false;
        break;
      }
    }
    if (!free || !any) continue;
    agg[static_cast<std::size_t>(i)] = n_agg;
    for (SpMat::InnerIterator it(a, i); it; ++it) {
      const int j = static_cast<int>(it.row());
      if (strong(i, j, it.value())) agg[static_cast<std::size_t>(j)] = n_agg;
    }
    ++n_agg;
  }
  // Pass 2: a free node joins the aggregate of its strongest pass-1 neighbour
  const std::vector<int> first = agg;
  for (int i = 0; i < n; ++i) {
    if (agg[static_cast<std::size_t>(i)] >= 0) continue;
    double best = 0.0;
    int best_agg = -1;
    for (SpMat::InnerIterator it(a, i); it; ++it) {
      const int j = static_cast<int>(it.row());
      const int aj = first[static_cast<std::size_t>(j)];
      if (aj < 0 || !strong(i, j, it.value())) continue;
      const double s = std::abs(it.value()) / std::sqrt(d[j]);
      if (s > best) {
        best = s;
        best_agg = aj;
      }
    }
    agg[static_cast<std::size_t>(i)] = best_agg;
  }
  // Pass 3: what is left forms aggregates with its free strong neighbours (or alone)
  for (int i = 0; i < n; ++i) {
    if (agg[static_cast<std::size_t>(i)] >= 0) continue;
    agg[static_cast<std::size_t>(i)] = n_agg;
    for (SpMat::InnerIterator it(a, i); it; ++it) {
      const int j = static_cast<int>(it.row());
      if (agg[static_cast<std::size_t>(j)] < 0 && strong(i, j, it.value()))
        agg[static_cast<std::size_t>(j)] = n_agg;
    }
    ++n_agg;
  }
  return n_agg;
}

}  // namespace

void AmgPcg::setup(const SpMat& a, const AmgSettings& settings) {
  settings_ = settings;
  levels_.clear();
  levels_.emplace_back();
  levels_[0].a = a;
  std::vector<int> agg;
  std::vector<Eigen::Triplet<double>> trip;
  // Coarsen: P = (I − ω D⁻¹ A) T, T the aggregate indicator; A_c = Pᵀ A P (Galerkin)
  for (;;) {
    const std::size_t l = levels_.size() - 1;
    const SpMat& al = levels_[l].a;
    const auto n = static_cast<int>(al.rows());
    levels_[l].inv_diag = al.diagonal().cwiseInverse();
    if (n <= settings_.coarse_size || static_cast<int>(levels_.size()) >= settings_.max_levels) break;
    const int n_agg = aggregate(al, settings_.strength, agg);
    if (n_agg >= n || n_agg == 0) break;
    trip.clear();
    for (int i = 0; i < n; ++i) trip.emplace_back(i, agg[static_cast<std::size_t>(i)], 1.0);
    SpMat t(n, n_agg);
    t.setFromTriplets(trip.begin(), trip.end());
    SpMat dat = al * t;
    const Eigen::VectorXd w = settings_.jacobi_weight * levels_[l].inv_diag;
    for (int k = 0; k < dat.outerSize(); ++k)
      for (SpMat::InnerIterator it(dat, k); it; ++it) it.valueRef() *= w[it.row()];
    SpMat p = t - dat;
    p.prune(0.0);
    SpMat r = p.transpose();
    SpMat ac = r * (al * p);
    levels_[l].p = std::move(p);
    levels_[l].r = std::move(r);
    levels_.emplace_back();
    levels_.back().a = std::move(ac);
  }
  coarse_.compute(levels_.back().a);
  for (Level& lv : levels_) {
    const auto n = lv.a.rows();
    lv.x.setZero(n);
    lv.b.setZero(n);
    lv.res.setZero(n);
  }
}

void AmgPcg::gauss_seidel(const Level& lv, Eigen::VectorXd& x, const Eigen::VectorXd& b,
                          bool forward) const {
  // Column i of the symmetric A is its row i: x_i += (b_i − Σ_k a_ik x_k) / a_ii
  const auto n = static_cast<int>(lv.a.rows());
  for (int s = 0; s < n; ++s) {
    const int i = forward ? s : n - 1 - s;
    double sum = 0.0;
    for (SpMat::InnerIterator it(lv.a, i); it; ++it) sum += it.value() * x[it.row()];
    x[i] += (b[i] - sum) * lv.inv_diag[i];
  }
}

void AmgPcg::vcycle(std::size_t l) {
  Level& lv = levels_[l];
  if (l + 1 == levels_.size()) {
    lv.x = coarse_.solve(lv.b);
    return;
  }
  // Pre-smooth (forward), coarse correction, post-smooth (backward): a symmetric operator
  lv.x.setZero();
  for (int s = 0; s < settings_.smoothing_sweeps; ++s) gauss_seidel(lv, lv.x, lv.b, true);
  lv.res = lv.b - lv.a * lv.x;
  levels_[l + 1].b = lv.r * lv.res;
  vcycle(l + 1);
  lv.x += lv.p * levels_[l + 1].x;
  for (int s = 0; s < settings_.smoothing_sweeps; ++s) gauss_seidel(lv, lv.x, lv.b, false);
}

int AmgPcg::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, double tol, int max_iterations) {
  const SpMat& a = levels_[0].a;
  const double bn = b.norm();
  if (bn == 0.0) {
    x.setZero(b.size());
    last_residual_ = 0.0;
    return 0;
  }
  // Preconditioned conjugate gradients, z = M⁻¹ r by one V-cycle
  r_ = b - a * x;
  auto precondition = [&]() {
    levels_[0].b = r_;
    vcycle(0);
    z_ = levels_[0].x;
  };
  precondition();
  p_ = z_;
  double rz = r_.dot(z_);
  for (int it = 1; it <= max_iterations; ++it) {
    q_ = a * p_;
    const double alpha = rz / p_.dot(q_);
    x += alpha * p_;
    r_ -= alpha * q_;
    last_residual_ = r_.norm() / bn;
    if (last_residual_ <= tol) return it;
    precondition();
    const double rz_new = r_.dot(z_);
    p_ = z_ + (rz_new / rz) * p_;
    rz = rz_new;
  }
  return -1;
}

}  // namespace drilos::core::detail
