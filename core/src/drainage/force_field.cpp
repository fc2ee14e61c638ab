// The fluid forces kept per particle and updated locally after a move of the network's
// geometry (FluidForceField, drainage.hpp). The update sums each touched particle's terms
// in the order of pressure_forces() and meniscus_forces(): pores ascending, then throats
// ascending, each term written as there, so that the result is theirs bit for bit.
#include <string>

#include "drilos/base/error.hpp"
#include "drilos/core/drainage.hpp"

namespace drilos::core {

void FluidForceField::assemble(const PoreNetwork& network, const DrainageState& state) {
  fluid_forces(network, state, force_, &wall_);  // validates the state against the network
  pore_pressures(state, pressure_);
  throat_pressures(network, state, pressure_, throat_pc_);
  indexed_ = false;
}

void FluidForceField::index(const PoreNetwork& network) {
  const auto n = static_cast<std::size_t>(network.n_particles);
  const std::int32_t n_pores = network.n_pores(), n_throats = network.n_throats();
  // Counting sort by particle; filling in element order keeps each particle's list ascending
  pore_offset_.assign(n + 1, 0);
  throat_offset_.assign(n + 1, 0);
  wall_pores_.clear();
  for (std::int32_t p = 0; p < n_pores; ++p) {
    bool wall = false;
    for (const std::int32_t id : network.pore_vertex[p]) {
      if (is_face_vertex(id)) wall = true;
      else ++pore_offset_[static_cast<std::size_t>(id) + 1];
    }
    if (wall) wall_pores_.push_back(p);
  }
  for (std::int32_t t = 0; t < n_throats; ++t)
    for (const std::int32_t id : network.throat_vertex[t])
      if (!is_face_vertex(id)) ++throat_offset_[static_cast<std::size_t>(id) + 1];
  for (std::size_t i = 0; i < n; ++i) {
    pore_offset_[i + 1] += pore_offset_[i];
    throat_offset_[i + 1] += throat_offset_[i];
  }
  pore_slot_.resize(static_cast<std::size_t>(pore_offset_[n]));
  throat_slot_.resize(static_cast<std::size_t>(throat_offset_[n]));
  std::vector<std::int32_t> cursor(pore_offset_.begin(), pore_offset_.end() - 1);
  for (std::int32_t p = 0; p < n_pores; ++p)
    for (int s = 0; s < 4; ++s) {
      const std::int32_t id = network.pore_vertex[p][s];
      if (!is_face_vertex(id)) pore_slot_[static_cast<std::size_t>(cursor[static_cast<std::size_t>(id)]++)] = 4 * p + s;
    }
  cursor.assign(throat_offset_.begin(), throat_offset_.end() - 1);
  for (std::int32_t t = 0; t < n_throats; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t id = network.throat_vertex[t][k];
      if (!is_face_vertex(id)) throat_slot_[static_cast<std::size_t>(cursor[static_cast<std::size_t>(id)]++)] = 3 * t + k;
    }
  stamp_.assign(n, 0);
  epoch_ = 0;
  indexed_ = true;
}

void FluidForceField::update(const PoreNetwork& network, const PoreMoveChanges& changes) {
  const auto n = static_cast<std::size_t>(network.n_particles);
  if (force_.size() != n || pressure_.size() != static_cast<std::size_t>(network.n_pores()) ||
      throat_pc_.size() != static_cast<std::size_t>(network.n_throats()))
    fail("", "FluidForceField::update",
         "a network of " + std::to_string(n) + " particles, " + std::to_string(network.n_pores()) + " pores, " +
             std::to_string(network.n_throats()) + " throats",
         "the assembled one (" + std::to_string(force_.size()) + ", " + std::to_string(pressure_.size()) + ", " +
             std::to_string(throat_pc_.size()) + ")");
  if (!indexed_) index(network);
  // The particles of the recomputed pores and throats, each once
  if (++epoch_ == 0) {
    stamp_.assign(n, 0);
    epoch_ = 1;
  }
  touched_.clear();
  auto touch = [&](std::int32_t id) {
    if (is_face_vertex(id) || stamp_[static_cast<std::size_t>(id)] == epoch_) return;
    stamp_[static_cast<std::size_t>(id)] = epoch_;
    touched_.push_back(id);
  };
  for (const std::int32_t p : changes.pores)
    for (const std::int32_t id : network.pore_vertex[p]) touch(id);
  for (const std::int32_t t : changes.throats)
    for (const std::int32_t id : network.throat_vertex[t]) touch(id);
  // Their sums again, term by term as pressure_forces() and meniscus_forces() write them
  for (const std::int32_t id : touched_) {
    const auto i = static_cast<std::size_t>(id);
    Vec3 f = Vec3::Zero();
    for (std::int32_t q = pore_offset_[i]; q < pore_offset_[i + 1]; ++q) {
      const std::int32_t slot = pore_slot_[static_cast<std::size_t>(q)];
      const std::int32_t p = slot / 4, s = slot % 4;
      const double P = pressure_[p];
      if (P == 0.0) continue;
      f += P * network.pore_force_factor[p][s];
    }
    for (std::int32_t q = throat_offset_[i]; q < throat_offset_[i + 1]; ++q) {
      const std::int32_t slot = throat_slot_[static_cast<std::size_t>(q)];
      const std::int32_t t = slot / 3, k = slot % 3;
      const double pc = throat_pc_[t];
      if (pc == 0.0) continue;
      f += pc * network.throat_meniscus_area[t][k] * network.throat_normal[t];
    }
    force_[i] = f;
  }
  // The walls' sums over their pores (a moved face or a moved grain of a face pore)
  wall_.fill(Vec3::Zero());
  for (const std::int32_t p : wall_pores_) {
    const double P = pressure_[p];
    if (P == 0.0) continue;
    const auto& ids = network.pore_vertex[p];
    for (int s = 0; s < 4; ++s) {
      if (!is_face_vertex(ids[s])) continue;
      const int face = face_of_vertex(ids[s]);
      wall_[face] += P * network.pore_wall_area[p][s] * face_outward_normal(face);
    }
  }
}

}  // namespace drilos::core
