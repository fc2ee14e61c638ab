// Cell list for the neighbour search (counting sort of particles into cubic cells).
#include <algorithm>
#include <cmath>

#include "dem/dem_internal.hpp"

namespace drilos::core::detail {

void build_grid(const std::vector<Vec3>& position, double min_cell_m, CellGrid& g) {
  const std::size_t n = position.size();
  // Bounding box of the particles
  Vec3 lo = Vec3::Constant(0.0), hi = Vec3::Constant(0.0);
  if (n > 0) {
    lo = hi = position[0];
    for (const Vec3& x : position) {
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
  }
  // Cell edge: at least min_cell_m, and no more than ~4 cells per particle
  double cell = min_cell_m > 0.0 ? min_cell_m : 1.0;
  const Vec3 extent = (hi - lo).cwiseMax(Vec3::Constant(cell * 1e-9));
  const double max_cells = 4.0 * static_cast<double>(n) + 64.0;
  for (;;) {
    const double cells = std::ceil(extent.x() / cell + 1e-12) * std::ceil(extent.y() / cell + 1e-12) *
                         std::ceil(extent.z() / cell + 1e-12);
    if (cells <= max_cells) break;
    cell *= std::cbrt(cells / max_cells) * 1.01;
  }
  g.lo = lo;
  g.cell_m = cell;
  for (int a = 0; a < 3; ++a)
    g.dims[static_cast<std::size_t>(a)] = std::max(1, static_cast<int>(std::ceil(extent[a] / cell + 1e-12)));
  const std::size_t n_cells = static_cast<std::size_t>(g.dims[0]) * static_cast<std::size_t>(g.dims[1]) *
                              static_cast<std::size_t>(g.dims[2]);
  // Counting sort by cell
  g.cell_start.assign(n_cells + 1, 0);
  g.particle_cell.resize(n);
  g.particles.resize(n);
  for (std::size_t p = 0; p < n; ++p) {
    const Vec3& x = position[p];
    const int c = (grid_coord(g, x.z(), lo.z(), g.dims[2]) * g.dims[1] +
                   grid_coord(g, x.y(), lo.y(), g.dims[1])) * g.dims[0] +
                  grid_coord(g, x.x(), lo.x(), g.dims[0]);
    g.particle_cell[p] = c;
    ++g.cell_start[static_cast<std::size_t>(c) + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) g.cell_start[c + 1] += g.cell_start[c];
  // Fill in ascending particle id, cell_start[c] serving as the running cursor of cell c
  const std::vector<std::int32_t>& cursor = g.particle_cell;
  for (std::size_t p = 0; p < n; ++p) {
    const auto c = static_cast<std::size_t>(cursor[p]);
    g.particles[static_cast<std::size_t>(g.cell_start[c])] = static_cast<std::int32_t>(p);
    ++g.cell_start[c];
  }
  // cell_start now holds the ends; shift back to starts
  for (std::size_t c = n_cells; c > 0; --c) g.cell_start[c] = g.cell_start[c - 1];
  g.cell_start[0] = 0;
}

}  // namespace drilos::core::detail
