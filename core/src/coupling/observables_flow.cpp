// Flow observables of the pore network: directional permeability of the water-filled
// network (pore-network Stokes flow, Poiseuille throat conductances) and the geometric
// tortuosity (shortest path through connected pores). docs/physics.md §6, paper §2.7, §4.2.
//
// Permeability: a pore network is a resistor network. Each throat t between pores i and j
// carries q_t = g_t (p_i − p_j), g_t = π r_t⁴ / (8 μ L_t) (Hagen–Poiseuille, r_t the throat
// inscribed radius, L_t = |c_i − c_j|). Mass balance Σ_j g_ij (p_i − p_j) = 0 in each
// interior pore with p fixed on the two face sets gives a symmetric positive definite
// system, solved by sparse Cholesky (Eigen SimplicialLDLT) or by conjugate gradients with
// an incomplete Cholesky preconditioner; Darcy's law then gives k = Q μ L_box / (A ΔP).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "drilos/base/error.hpp"
#include "coupling/observables_amg.hpp"
#include "drilos/core/observables.hpp"

namespace drilos::core {

namespace {

using SpMat = Eigen::SparseMatrix<double>;

// Pore → (neighbour, throat) lists over open throats (radius > 0) whose two pores are open
// (CSR, reused)
void build_adjacency(const FlowGraph& g, std::span<const std::uint8_t> open,
                     std::vector<std::int32_t>& start, std::vector<std::int32_t>& adj) {
  const std::size_t n = g.n_pores(), m = g.n_throats();
  auto is_open = [&](std::int32_t i) { return open.empty() || open[static_cast<std::size_t>(i)]; };
  // Degrees, then their prefix sums
  start.assign(n + 1, 0);
  for (std::size_t t = 0; t < m; ++t) {
    const std::int32_t i = g.throat_pores[t][0], j = g.throat_pores[t][1];
    if (!is_open(i) || !is_open(j) || i == j || !(g.throat_radius[t] > 0.0)) continue;
    ++start[static_cast<std::size_t>(i) + 1];
    ++start[static_cast<std::size_t>(j) + 1];
  }
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  adj.resize(2 * static_cast<std::size_t>(start[n]));
  // Fill with start[i] as the cursor of pore i, then shift the offsets back by one pore
  auto put = [&](std::int32_t i, std::int32_t j, std::int32_t t) {
    const auto c = static_cast<std::size_t>(start[static_cast<std::size_t>(i)]++);
    adj[2 * c] = j;
    adj[2 * c + 1] = t;
  };
  for (std::size_t t = 0; t < m; ++t) {
    const std::int32_t i = g.throat_pores[t][0], j = g.throat_pores[t][1];
    if (!is_open(i) || !is_open(j) || i == j || !(g.throat_radius[t] > 0.0)) continue;
    put(i, j, static_cast<std::int32_t>(t));
    put(j, i, static_cast<std::int32_t>(t));
  }
  for (std::size_t i = n; i > 0; --i) start[i] = start[i - 1];
  start[0] = 0;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Graph validation
// ---------------------------------------------------------------------------------------
void validate(const FlowGraph& g) {
  const std::size_t n = g.n_pores(), m = g.n_throats();
  auto sz = [](std::size_t v) { return std::to_string(v); };
  require(g.pore_faces.size() == n, "FlowGraph: pore_faces has " + sz(g.pore_faces.size()) +
                                        " entries, expected n_pores = " + sz(n));
  require(g.pore_volume.empty() || g.pore_volume.size() == n,
          "FlowGraph: pore_volume has " + sz(g.pore_volume.size()) +
              " entries, expected 0 or n_pores = " + sz(n));
  require(g.throat_pores.size() == m, "FlowGraph: throat_pores has " +
                                          sz(g.throat_pores.size()) +
                                          " entries, expected n_throats = " + sz(m));
  require(g.throat_area.empty() || g.throat_area.size() == m,
          "FlowGraph: throat_area has " + sz(g.throat_area.size()) +
              " entries, expected 0 or n_throats = " + sz(m));
  for (std::size_t k = 0; k < 2 * m; ++k) {
    const std::int32_t p = g.throat_pores[k / 2][k % 2];
    if (p < 0 || static_cast<std::size_t>(p) >= n)
      throw Error("FlowGraph: throat " + sz(k / 2) + " joins pore " + std::to_string(p) +
                  ", expected an index in [0, " + sz(n) + ")");
  }
  for (std::size_t t = 0; t < m; ++t)
    if (!(g.throat_radius[t] >= 0.0) || !std::isfinite(g.throat_radius[t]))
      throw Error("FlowGraph: throat " + sz(t) + " has radius " +
                  std::to_string(g.throat_radius[t]) + " m, expected a finite value >= 0");
}

// ---------------------------------------------------------------------------------------
// Directional permeability
// ---------------------------------------------------------------------------------------
struct PermeabilityWorkspace {
  std::vector<std::int32_t> adj_start, adj;  // CSR adjacency of the open subgraph
  std::vector<std::int32_t> unknown;         // pore → unknown index; kInlet/kOutlet/kOff
  std::vector<std::int32_t> stack;
  std::vector<std::uint8_t> reach;           // bit 1: joined to the inlet, bit 2: to the outlet
  std::vector<double> conductance;           // [m³ Pa⁻¹ s⁻¹] per throat (0 if closed)
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::VectorXd rhs, p;
  SpMat matrix;
  Eigen::SimplicialLDLT<SpMat> ldlt;
  detail::AmgPcg amg;
};

PermeabilityWorkspaceHandle::PermeabilityWorkspaceHandle() : ws(new PermeabilityWorkspace) {}
PermeabilityWorkspaceHandle::~PermeabilityWorkspaceHandle() { delete ws; }

AxisFlow directional_permeability(const FlowGraph& g, std::span<const std::uint8_t> open,
                                  int axis, const Vec3& box_lo, const Vec3& box_hi,
                                  const PermeabilitySettings& s,
                                  PermeabilityWorkspaceHandle& handle) {
  constexpr std::int32_t kOff = -1, kInlet = -2, kOutlet = -3;
  require(axis >= 0 && axis <= 2,
          "directional_permeability: axis = " + std::to_string(axis) + ", expected 0, 1 or 2");
  require(open.size() == g.n_pores(), "directional_permeability: open mask has " +
                                          std::to_string(open.size()) +
                                          " entries, expected n_pores = " +
                                          std::to_string(g.n_pores()));
  require(s.conductance != Conductance::kVoidAreaPoiseuille ||
              g.throat_area.size() == g.n_throats(),
          "directional_permeability: kVoidAreaPoiseuille needs throat_area, found none");
  require(s.viscosity > 0.0 && s.pressure_drop > 0.0,
          "directional_permeability: viscosity and pressure_drop must be > 0");
  PermeabilityWorkspace& w = *handle.ws;
  const std::size_t n = g.n_pores(), m = g.n_throats();
  const std::uint8_t lo_bit = face_bit(box_face(axis, 0)), hi_bit = face_bit(box_face(axis, 1));
  AxisFlow out;

  // Throat conductances, Hagen–Poiseuille: g = π r⁴ / (8 μ L)  or  A r² / (8 μ L)
  w.conductance.assign(m, 0.0);
  for (std::size_t t = 0; t < m; ++t) {
    const auto i = static_cast<std::size_t>(g.throat_pores[t][0]);
    const auto j = static_cast<std::size_t>(g.throat_pores[t][1]);
    if (!open[i] || !open[j] || i == j || !(g.throat_radius[t] > 0.0)) continue;
    const double len = std::max(s.min_length, (g.pore_centre[i] - g.pore_centre[j]).norm());
    const double r = g.throat_radius[t];
    const double area = s.conductance == Conductance::kInscribedPoiseuille
                            ? std::numbers::pi * r * r
                            : g.throat_area[t];
    w.conductance[t] = area * r * r / (8.0 * s.viscosity * len);
  }
  build_adjacency(g, open, w.adj_start, w.adj);

  // Face pores hold Dirichlet pressures (inlet wins if a pore touches both faces)
  w.unknown.assign(n, kOff);
  for (std::size_t i = 0; i < n; ++i) {
    if (!open[i]) continue;
    if (g.pore_faces[i] & lo_bit) {
      w.unknown[i] = kInlet;
    } else if (g.pore_faces[i] & hi_bit) {
      w.unknown[i] = kOutlet;
    }
  }

  // Interior pores reached from both faces through interior pores carry the flow: they are
  // the unknowns. A region joined to one face only sits at that face's pressure (no flux).
  w.reach.assign(n, 0);
  auto sweep = [&](std::int32_t seed_tag, std::uint8_t bit) {
    w.stack.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (w.unknown[i] == seed_tag) w.stack.push_back(static_cast<std::int32_t>(i));
    while (!w.stack.empty()) {
      const auto i = static_cast<std::size_t>(w.stack.back());
      w.stack.pop_back();
      for (std::int32_t e = w.adj_start[i]; e < w.adj_start[i + 1]; ++e) {
        const auto j = static_cast<std::size_t>(w.adj[2 * static_cast<std::size_t>(e)]);
        if (w.unknown[j] == kOff && !(w.reach[j] & bit)) {
          w.reach[j] |= bit;
          w.stack.push_back(static_cast<std::int32_t>(j));
        } else if (bit == 1 && w.unknown[j] == kOutlet) {
          out.percolating = true;  // an inlet region touches an outlet pore
        }
      }
    }
  };
  sweep(kInlet, 1);
  sweep(kOutlet, 2);
  int n_unknowns = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (w.reach[i] == 3) w.unknown[i] = n_unknowns++;
  out.n_unknowns = n_unknowns;
  if (!out.percolating) return out;

  // Assemble the mass balance Σ_j g_ij (p_i − p_j) = 0 with Dirichlet faces moved to b
  const double dp = s.pressure_drop;
  w.triplets.clear();
  w.rhs.setZero(n_unknowns);
  for (std::size_t t = 0; t < m; ++t) {
    const double gt = w.conductance[t];
    if (gt == 0.0) continue;
    const std::int32_t ui = w.unknown[static_cast<std::size_t>(g.throat_pores[t][0])];
    const std::int32_t uj = w.unknown[static_cast<std::size_t>(g.throat_pores[t][1])];
    if (ui >= 0) {
      w.triplets.emplace_back(ui, ui, gt);
      if (uj >= 0) w.triplets.emplace_back(ui, uj, -gt);
      else if (uj == kInlet) w.rhs[ui] += gt * dp;
    }
    if (uj >= 0) {
      w.triplets.emplace_back(uj, uj, gt);
      if (ui >= 0) w.triplets.emplace_back(uj, ui, -gt);
      else if (ui == kInlet) w.rhs[uj] += gt * dp;
    }
  }

  // Solve A p = b
  w.p.setZero(n_unknowns);
  if (n_unknowns > 0) {
    w.matrix.resize(n_unknowns, n_unknowns);
    w.matrix.setFromTriplets(w.triplets.begin(), w.triplets.end());
    const bool direct = s.solver == FlowSolver::kCholesky ||
                        (s.solver == FlowSolver::kAuto && n_unknowns <= 10000);
    if (direct) {
      w.ldlt.compute(w.matrix);
      if (w.ldlt.info() != Eigen::Success)
        throw Error("directional_permeability: sparse Cholesky failed on " +
                    std::to_string(n_unknowns) + " unknowns (axis " + std::to_string(axis) +
                    "), expected a positive definite network matrix");
      w.p = w.ldlt.solve(w.rhs);
    } else {
      // Conjugate gradients with an algebraic multigrid preconditioner
      w.amg.setup(w.matrix);
      const int max_it = std::max(200, n_unknowns / 10);
      const int iterations = w.amg.solve(w.rhs, w.p, s.cg_tolerance, max_it);
      if (iterations < 0)
        throw Error("directional_permeability: AMG-preconditioned conjugate gradients did not "
                    "converge in " + std::to_string(max_it) + " iterations (relative residual " +
                    std::to_string(w.amg.last_residual()) + ", axis " + std::to_string(axis) +
                    "), expected < " + std::to_string(s.cg_tolerance));
      out.iterations = iterations;
    }
    const double bn = w.rhs.norm();
    out.residual = bn > 0.0 ? (w.matrix * w.p - w.rhs).norm() / bn : 0.0;
  }

  // Fluxes leaving the inlet pores and entering the outlet pores (a region joined to one
  // face only, kOff, sits at that face's pressure: its throats carry nothing)
  auto pressure = [&](std::int32_t u) {
    return u >= 0 ? w.p[u] : (u == kInlet ? dp : 0.0);
  };
  for (std::size_t t = 0; t < m; ++t) {
    const double gt = w.conductance[t];
    if (gt == 0.0) continue;
    const std::int32_t ui = w.unknown[static_cast<std::size_t>(g.throat_pores[t][0])];
    const std::int32_t uj = w.unknown[static_cast<std::size_t>(g.throat_pores[t][1])];
    if (ui == kOff || uj == kOff) continue;
    if ((ui == kInlet) != (uj == kInlet)) {
      const double q = gt * (pressure(ui) - pressure(uj));
      out.inflow += ui == kInlet ? q : -q;
    }
    if ((ui == kOutlet) != (uj == kOutlet)) {
      const double q = gt * (pressure(ui) - pressure(uj));
      out.outflow += uj == kOutlet ? q : -q;
    }
  }

  // Mass conservation check of the solution
  out.imbalance = out.inflow > 0.0 ? std::abs(out.inflow - out.outflow) / out.inflow : 0.0;
  if (!(out.imbalance <= s.max_imbalance))
    throw Error("directional_permeability: inflow " + std::to_string(out.inflow) +
                " m³/s and outflow " + std::to_string(out.outflow) + " m³/s differ by " +
                std::to_string(out.imbalance) + " (axis " + std::to_string(axis) +
                "), expected < max_imbalance = " + std::to_string(s.max_imbalance));

  // Darcy: k = Q μ L / (A ΔP)
  const Vec3 size = box_hi - box_lo;
  const double area = size.prod() / size[axis];
  out.permeability = out.inflow * s.viscosity * size[axis] / (area * dp);
  return out;
}

// ---------------------------------------------------------------------------------------
// Geometric tortuosity
// ---------------------------------------------------------------------------------------
TortuosityResult geometric_tortuosity(const FlowGraph& g, std::span<const std::uint8_t> open,
                                      int axis, const Vec3& box_lo, const Vec3& box_hi,
                                      TortuosityWorkspace& w) {
  require(axis >= 0 && axis <= 2,
          "geometric_tortuosity: axis = " + std::to_string(axis) + ", expected 0, 1 or 2");
  require(open.empty() || open.size() == g.n_pores(),
          "geometric_tortuosity: open mask has " + std::to_string(open.size()) +
              " entries, expected 0 or n_pores = " + std::to_string(g.n_pores()));
  const std::size_t n = g.n_pores();
  const std::uint8_t lo_bit = face_bit(box_face(axis, 0)), hi_bit = face_bit(box_face(axis, 1));
  const double z_lo = box_lo[axis], z_hi = box_hi[axis], height = z_hi - z_lo;
  auto is_open = [&](std::size_t i) { return open.empty() || open[i]; };
  build_adjacency(g, open, w.adj_start, w.adj);
  TortuosityResult out;
  out.tortuosity = std::numeric_limits<double>::quiet_NaN();
  out.mean_tortuosity = out.tortuosity;

  // Sources: open pores on the high face, entry cost = distance from the face plane
  constexpr double kInf = std::numeric_limits<double>::infinity();
  w.dist.assign(n, kInf);
  w.prev.assign(n, -1);
  w.heap.clear();
  auto cmp = [](const std::pair<double, std::int32_t>& a, const std::pair<double, std::int32_t>& b) {
    return a.first > b.first;
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (!is_open(i) || !(g.pore_faces[i] & hi_bit)) continue;
    w.dist[i] = std::max(0.0, z_hi - g.pore_centre[i][axis]);
    w.heap.emplace_back(w.dist[i], static_cast<std::int32_t>(i));
  }
  std::make_heap(w.heap.begin(), w.heap.end(), cmp);

  // Dijkstra over open throats, weight = |c_i − c_j|
  while (!w.heap.empty()) {
    std::pop_heap(w.heap.begin(), w.heap.end(), cmp);
    const auto [d, i] = w.heap.back();
    w.heap.pop_back();
    const auto iu = static_cast<std::size_t>(i);
    if (d > w.dist[iu]) continue;
    for (std::int32_t e = w.adj_start[iu]; e < w.adj_start[iu + 1]; ++e) {
      const std::int32_t j = w.adj[2 * static_cast<std::size_t>(e)];
      const auto ju = static_cast<std::size_t>(j);
      const double nd = d + (g.pore_centre[iu] - g.pore_centre[ju]).norm();
      if (nd < w.dist[ju]) {
        w.dist[ju] = nd;
        w.prev[ju] = i;
        w.heap.emplace_back(nd, j);
        std::push_heap(w.heap.begin(), w.heap.end(), cmp);
      }
    }
  }

  // Sinks: open pores on the low face, exit cost = distance to the face plane
  double best = kInf, sum = 0.0;
  std::int32_t best_pore = -1;
  int n_reached = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!is_open(i) || !(g.pore_faces[i] & lo_bit) || w.dist[i] == kInf) continue;
    const double total = w.dist[i] + std::max(0.0, g.pore_centre[i][axis] - z_lo);
    sum += total;
    ++n_reached;
    if (total < best) {
      best = total;
      best_pore = static_cast<std::int32_t>(i);
    }
  }
  if (best_pore < 0) return out;
  out.connected = true;
  out.path_length = best;
  out.tortuosity = best / height;
  out.mean_tortuosity = sum / n_reached / height;
  for (std::int32_t i = best_pore; i >= 0; i = w.prev[static_cast<std::size_t>(i)]) ++out.n_path_pores;
  return out;
}

}  // namespace drilos::core
