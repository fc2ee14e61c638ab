// Quasi-static invasion with trapping (seed §2.2; Yuan & Chareyre 2017, 2021): the
// invade → update_trapping stages of a drainage step, on an abstract PoreGraph. Every search
// is an explicit stack (no recursion: 10⁵–10⁶ pores).
#include <cmath>
#include <string>

#include "drilos/base/error.hpp"
#include "drilos/core/drainage.hpp"

namespace drilos::core {

namespace {

constexpr std::uint8_t kYes = 1, kNo = 0;

void validate_faces_and_gamma(const DrainageSettings& s) {
  if (!(s.surface_tension > 0.0) || !std::isfinite(s.surface_tension))
    fail("", "drainage settings: surface_tension", std::to_string(s.surface_tension), "finite γ > 0 [N/m]");
  auto check_faces = [](std::uint8_t mask, const char* name) {
    if (mask == 0 || mask > 0x3F)
      fail("", std::string("drainage settings: ") + name, "face mask " + std::to_string(mask),
           "a non-empty set of box faces (xmin, xmax, ymin, ymax, zmin, zmax)");
  };
  check_faces(s.air_faces, "air_faces");
  check_faces(s.water_faces, "water_faces");
  if (s.air_faces & s.water_faces)
    fail("", "drainage settings: air_faces, water_faces",
         "face mask " + std::to_string(s.air_faces & s.water_faces) + " in both",
         "disjoint air and water reservoir faces");
}

void check_sizes(const PoreGraph& g, const DrainageState& st, const char* where) {
  const auto n = static_cast<std::size_t>(g.n_pores());
  if (g.pore_radius.size() != n || g.pore_faces.size() != n || g.pore_throat_offset.size() != n + 1 ||
      g.throat_entry_radius.size() != g.throat_pores.size())
    fail("", where, "a pore graph with inconsistent array sizes", "n_pores / n_throats entries per array");
  if (st.phase.size() != n || st.trapped.size() != n || st.trap_pc.size() != n || st.in_reservoir.size() != n)
    fail("", where, "a drainage state of " + std::to_string(st.phase.size()) + " pores",
         std::to_string(n) + " pores (the graph's)");
}

bool is_air_reservoir(const PoreGraph& g, std::int32_t p, const DrainageSettings& s) {
  return (g.pore_faces[p] & s.air_faces) != 0;
}
bool is_water_reservoir(const PoreGraph& g, std::int32_t p, const DrainageSettings& s) {
  return (g.pore_faces[p] & s.water_faces) != 0 && !is_air_reservoir(g, p, s);
}

template <class Visit>
void for_each_neighbour(const PoreGraph& g, std::int32_t p, Visit&& visit) {
  for (std::int32_t k = g.pore_throat_offset[p]; k < g.pore_throat_offset[p + 1]; ++k) {
    const std::int32_t t = g.pore_throat[k];
    const auto& tp = g.throat_pores[t];
    visit(t, tp[0] == p ? tp[1] : tp[0]);
  }
}

// Returns the number of water pores newly trapped.
std::int64_t flood_reservoirs(const PoreGraph& g, DrainageState& st, const DrainageSettings& s) {
  const std::int32_t n = g.n_pores();
  if (!s.trapping) {  // both phases connected to their reservoirs (films): nothing trapped
    std::fill(st.in_reservoir.begin(), st.in_reservoir.end(), kYes);
    std::fill(st.trapped.begin(), st.trapped.end(), kNo);
    std::fill(st.trap_pc.begin(), st.trap_pc.end(), 0.0);
    return 0;
  }
  auto& stack = st.stack;
  std::fill(st.in_reservoir.begin(), st.in_reservoir.end(), kNo);
  // Water connected through untrapped water to the water reservoir
  stack.clear();
  for (std::int32_t p = 0; p < n; ++p)
    if (is_water_reservoir(g, p, s) && st.phase[p] == kWater) { st.in_reservoir[p] = kYes; stack.push_back(p); }
  while (!stack.empty()) {
    const std::int32_t p = stack.back();
    stack.pop_back();
    for_each_neighbour(g, p, [&](std::int32_t, std::int32_t q) {
      if (st.phase[q] == kWater && !st.trapped[q] && !st.in_reservoir[q]) { st.in_reservoir[q] = kYes; stack.push_back(q); }
    });
  }
  // Air connected through air to the air reservoir (trapped air rejoins when connected)
  for (std::int32_t p = 0; p < n; ++p)
    if (is_air_reservoir(g, p, s) && st.phase[p] == kAir) { st.in_reservoir[p] = kYes; stack.push_back(p); }
  while (!stack.empty()) {
    const std::int32_t p = stack.back();
    stack.pop_back();
    for_each_neighbour(g, p, [&](std::int32_t, std::int32_t q) {
      if (st.phase[q] == kAir && !st.in_reservoir[q]) { st.in_reservoir[q] = kYes; stack.push_back(q); }
    });
  }
  // Whatever is cut off is trapped; trapped water keeps the pc at which it was trapped
  std::int64_t newly = 0;
  for (std::int32_t p = 0; p < n; ++p) {
    if (st.in_reservoir[p]) {
      if (st.phase[p] == kAir) st.trapped[p] = kNo;  // reconnected air
      continue;
    }
    if (st.phase[p] == kWater && !st.trapped[p]) { st.trap_pc[p] = st.pc; ++newly; }
    st.trapped[p] = kYes;
  }
  return newly;
}

}  // namespace

std::vector<double> DrainageSettings::default_pc_steps(double first, double last, double step) {
  std::vector<double> pcs;
  if (!(step > 0.0) || !(first > 0.0) || !(last >= first)) return pcs;
  const auto n = static_cast<std::int64_t>(std::floor((last - first) / step + 1e-9)) + 1;
  for (std::int64_t k = 0; k < n; ++k) pcs.push_back(first + static_cast<double>(k) * step);
  return pcs;
}

void validate(const DrainageSettings& s) {
  validate_faces_and_gamma(s);
  if (s.pc_steps.empty()) fail("", "drainage settings: pc_steps", "an empty list", "at least one pc [Pa]");
  for (std::size_t k = 0; k < s.pc_steps.size(); ++k) {
    const double pc = s.pc_steps[k];
    if (!(pc > 0.0) || !std::isfinite(pc))
      fail("", "drainage settings: pc_steps[" + std::to_string(k) + "]", std::to_string(pc), "finite pc > 0 [Pa]");
    if (k > 0 && !(pc > s.pc_steps[k - 1]))
      fail("", "drainage settings: pc_steps[" + std::to_string(k) + "]",
           std::to_string(pc) + " after " + std::to_string(s.pc_steps[k - 1]), "strictly increasing pc [Pa]");
  }
}

PoreGraph graph_of(const PoreNetwork& net) {
  return PoreGraph{net.pore_volume, net.pore_radius, net.pore_faces, net.throat_pores,
                   net.throat_entry_radius, net.pore_throat_offset, net.pore_throat};
}

DrainageState saturated_state(const PoreGraph& g, const DrainageSettings& s) {
  validate(s);
  const auto n = static_cast<std::size_t>(g.n_pores());
  if (n == 0) fail("", "saturated_state", "a network of 0 pores", "at least one pore");
  DrainageState st;
  st.phase.assign(n, kWater);
  st.trapped.assign(n, kNo);
  st.trap_pc.assign(n, 0.0);
  st.in_reservoir.assign(n, kNo);
  st.stack.reserve(n);
  bool has_air = false, has_water = false;
  for (std::size_t p = 0; p < n; ++p) {
    if (is_air_reservoir(g, static_cast<std::int32_t>(p), s)) { st.phase[p] = kAir; has_air = true; }
    if (is_water_reservoir(g, static_cast<std::int32_t>(p), s)) has_water = true;
  }
  if (!has_air)
    fail("", "saturated_state", "no pore touching the air reservoir faces (mask " + std::to_string(s.air_faces) + ")",
         "pores on the air face (a packing that spans the box)");
  if (!has_water)
    fail("", "saturated_state", "no pore touching the water reservoir faces (mask " + std::to_string(s.water_faces) + ")",
         "pores on the water face (a packing that spans the box)");
  check_sizes(g, st, "saturated_state");
  flood_reservoirs(g, st, s);
  return st;
}

DrainageState saturated_state(const PoreNetwork& net, const DrainageSettings& s) {
  return saturated_state(graph_of(net), s);
}

void update_trapping(const PoreGraph& g, DrainageState& st, const DrainageSettings& s) {
  validate_faces_and_gamma(s);
  check_sizes(g, st, "update_trapping");
  flood_reservoirs(g, st, s);
}

InvasionReport invade(const PoreGraph& g, DrainageState& st, double pc, const DrainageSettings& s) {
  validate_faces_and_gamma(s);
  check_sizes(g, st, "invade");
  if (!(pc >= 0.0) || !std::isfinite(pc)) fail("", "invade", "pc = " + std::to_string(pc), "finite pc >= 0 [Pa]");
  InvasionReport rep;
  st.pc = pc;
  const double gamma = s.surface_tension;
  const std::int32_t n = g.n_pores();
  // Air invades across throat t into water pore q when pc > γ / r_entry(t) and
  // pc > γ / R_body(q), strictly (Young–Laplace with the MS-P entry radius)
  auto admits = [&](std::int32_t t, std::int32_t q) {
    const double rt = g.throat_entry_radius[t], rb = g.pore_radius[q];
    return rt > 0.0 && rb > 0.0 && pc > gamma / rt && pc > gamma / rb;
  };
  auto& stack = st.stack;
  stack.clear();
  for (std::int32_t p = 0; p < n; ++p)
    if (st.phase[p] == kAir && st.in_reservoir[p]) stack.push_back(p);
  // Grow the reservoir-connected air until nothing more can be invaded
  while (!stack.empty()) {
    const std::int32_t p = stack.back();
    stack.pop_back();
    for_each_neighbour(g, p, [&](std::int32_t t, std::int32_t q) {
      if (st.phase[q] != kWater || st.trapped[q] || is_water_reservoir(g, q, s) || !admits(t, q)) return;
      st.phase[q] = kAir;
      st.in_reservoir[q] = kYes;
      ++rep.n_invaded;
      stack.push_back(q);
    });
  }
  // Re-flood the reservoirs: what lost its reservoir is trapped
  rep.n_newly_trapped_water = flood_reservoirs(g, st, s);
  for (std::int32_t p = 0; p < n; ++p) {
    if (st.trapped[p]) (st.phase[p] == kWater ? rep.n_trapped_water : rep.n_trapped_air)++;
    if (st.phase[p] == kAir && st.in_reservoir[p] && !rep.breakthrough)
      for_each_neighbour(g, p, [&](std::int32_t, std::int32_t q) {
        if (is_water_reservoir(g, q, s)) rep.breakthrough = true;
      });
  }
  rep.saturation = saturation(g, st, s);
  return rep;
}

InvasionReport invade(const PoreNetwork& net, DrainageState& st, double pc, const DrainageSettings& s) {
  if (!net.has_throat_radii)
    fail("", "invade", "a network built without throat entry radii (compute_throat_radii = false)",
         "a network built with compute_throat_radii = true");
  if (!net.has_pore_sizes)
    fail("", "invade", "a network built without pore volumes and body radii (compute_pore_sizes = false)",
         "a network built with compute_pore_sizes = true");
  return invade(graph_of(net), st, pc, s);
}

double saturation(const PoreGraph& g, const DrainageState& st, const DrainageSettings& s) {
  double water = 0.0, total = 0.0;
  for (std::int32_t p = 0; p < g.n_pores(); ++p) {
    if (!s.boundary_pores_in_saturation && g.pore_faces[p] != 0) continue;
    total += g.pore_volume[p];
    if (st.phase[p] == kWater) water += g.pore_volume[p];
  }
  if (!(total > 0.0))
    fail("", "saturation", "no counted pore volume (all pores touch the box faces?)",
         "interior pores, or boundary_pores_in_saturation = true");
  return water / total;
}

double saturation(const PoreNetwork& net, const DrainageState& st, const DrainageSettings& s) {
  if (!net.has_pore_sizes)
    fail("", "saturation", "a network built without pore volumes (compute_pore_sizes = false)",
         "a network built with compute_pore_sizes = true");
  return saturation(graph_of(net), st, s);
}

void pore_pressures(const DrainageState& st, std::vector<double>& pressure_out) {
  const std::size_t n = st.phase.size();
  pressure_out.resize(n);
  for (std::size_t p = 0; p < n; ++p) {
    if (st.phase[p] == kAir) pressure_out[p] = 0.0;
    else pressure_out[p] = st.trapped[p] ? -st.trap_pc[p] : -st.pc;
  }
}

}  // namespace drilos::core
