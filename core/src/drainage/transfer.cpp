// Phase transfer after re-triangulation (docs/physics.md §4, seed §2.2 "the mesh of the
// triangulation was updated according to the particle movement") and the fluid forces of a
// drainage state.
#include <string>

#include "drilos/base/error.hpp"
#include "drilos/core/drainage.hpp"
#include "pore/locate.hpp"

namespace drilos::core {

namespace {
void check_state(const PoreNetwork& net, const DrainageState& st, const char* where) {
  const auto n = static_cast<std::size_t>(net.n_pores());
  if (st.phase.size() != n || st.trapped.size() != n || st.trap_pc.size() != n)
    fail("", where, "a drainage state of " + std::to_string(st.phase.size()) + " pores",
         std::to_string(n) + " pores (the network's)");
}
}  // namespace

std::vector<std::uint8_t> transfer_phases(const PoreNetwork& old_net, const DrainageState& old_state,
                                          const PoreNetwork& new_net) {
  check_state(old_net, old_state, "transfer_phases");
  // Each new pore takes the phase of the old pore holding its centre (water if none)
  const auto owner = detail::locate_pore_centres(old_net, new_net);
  std::vector<std::uint8_t> phase(owner.size(), kWater);
  for (std::size_t p = 0; p < owner.size(); ++p)
    if (owner[p] >= 0) phase[p] = old_state.phase[owner[p]];
  return phase;
}

DrainageState transfer_state(const PoreNetwork& old_net, const DrainageState& old_state,
                             const PoreNetwork& new_net, const DrainageSettings& settings) {
  check_state(old_net, old_state, "transfer_state");
  const auto owner = detail::locate_pore_centres(old_net, new_net);
  const auto n = static_cast<std::size_t>(new_net.n_pores());
  DrainageState st;
  st.pc = old_state.pc;
  st.phase.assign(n, kWater);
  st.trapped.assign(n, 0);
  st.trap_pc.assign(n, 0.0);
  st.in_reservoir.assign(n, 0);
  st.stack.reserve(n);
  // Carry phase, trapped flag and trap pressure from the old pore that holds the centre
  for (std::size_t p = 0; p < n; ++p) {
    const std::int32_t o = owner[p];
    if (o < 0) continue;
    st.phase[p] = old_state.phase[o];
    st.trapped[p] = old_state.trapped[o];
    st.trap_pc[p] = old_state.trap_pc[o];
  }
  // Reservoir pores keep their reservoir's phase
  for (std::size_t p = 0; p < n; ++p) {
    if (new_net.pore_faces[p] & settings.air_faces) {
      st.phase[p] = kAir;
      st.trapped[p] = 0;
    } else if (new_net.pore_faces[p] & settings.water_faces) {
      st.phase[p] = kWater;
      st.trapped[p] = 0;
      st.trap_pc[p] = 0.0;
    }
  }
  update_trapping(graph_of(new_net), st, settings);
  return st;
}

void fluid_forces(const PoreNetwork& network, const DrainageState& state, std::vector<Vec3>& force_out,
                  std::array<Vec3, 6>* wall_force_out) {
  check_state(network, state, "fluid_forces");
  std::vector<double> pressure;
  pore_pressures(state, pressure);
  pressure_forces(network, pressure, force_out, wall_force_out);
  std::vector<double> throat_pc;
  throat_pressures(network, state, pressure, throat_pc);
  meniscus_forces(network, throat_pc, force_out);
}

void throat_pressures(const PoreNetwork& network, const DrainageState& state, const std::vector<double>& pressure,
                      std::vector<double>& pc_out) {
  // Menisci sit on the throats between an air pore and a water pore
  pc_out.assign(static_cast<std::size_t>(network.n_throats()), 0.0);
  for (std::int32_t t = 0; t < network.n_throats(); ++t) {
    const auto [a, b] = network.throat_pores[t];
    if (state.phase[a] != state.phase[b]) pc_out[t] = pressure[a] - pressure[b];
  }
}

}  // namespace drilos::core
