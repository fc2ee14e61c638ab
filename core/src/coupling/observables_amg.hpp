#pragma once
// Conjugate gradients preconditioned by aggregation algebraic multigrid (aggregates of
// Vaněk, Mandel & Brezina 1996, used unsmoothed), for the symmetric positive definite pore-network pressure
// matrices of observables_flow.cpp. Pore conductances span many decades (g ∝ r⁴), which
// stalls Jacobi- or incomplete-Cholesky-preconditioned CG; aggregating along strong
// connections, |a_ij| ≥ θ √(a_ii a_jj), follows the conductive paths and keeps the iteration
// count nearly independent of size and contrast. Internal to drilos::core.
#include <vector>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

namespace drilos::core::detail {

struct AmgSettings {
  double strength = 0.08;      // θ of the strength of connection
  // ω of the prolongator smoother P = (I − ω D⁻¹ A) T. 0 = plain aggregation (P = T): the
  // smoothed prolongator densifies the coarse operators of these high-contrast networks
  // (measured: 312k non-zeros on a 559-unknown level), plain aggregation keeps them sparse.
  double jacobi_weight = 0.0;
  int coarse_size = 400;       // direct solve below this many unknowns
  int max_levels = 20;
  int smoothing_sweeps = 2;    // symmetric Gauss–Seidel sweeps before and after
};

class AmgPcg {
 public:
  using SpMat = Eigen::SparseMatrix<double>;
  // Builds the hierarchy for A (full symmetric storage).
  void setup(const SpMat& a, const AmgSettings& settings = {});
  // Solves A x = b to ‖b − A x‖ ≤ tol ‖b‖; x holds the initial guess. Returns iterations,
  // or −1 if max_iterations is reached.
  int solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, double tol, int max_iterations);
  double last_residual() const { return last_residual_; }
  int n_levels() const { return static_cast<int>(levels_.size()); }

 private:
  struct Level {
    SpMat a;         // operator on this level
    SpMat p;         // prolongator to this level from the next coarser one
    SpMat r;         // restriction = pᵀ
    Eigen::VectorXd inv_diag, x, b, res;
  };
  void vcycle(std::size_t l);
  void gauss_seidel(const Level& lv, Eigen::VectorXd& x, const Eigen::VectorXd& b, bool forward) const;
  std::vector<Level> levels_;
  Eigen::SimplicialLDLT<SpMat> coarse_;
  AmgSettings settings_;
  Eigen::VectorXd r_, z_, p_, q_;
  double last_residual_ = 0.0;
};

}  // namespace drilos::core::detail
