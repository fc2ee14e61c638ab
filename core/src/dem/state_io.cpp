// State persistence in HDF5. Everything that shapes the future of a run is stored (the
// kinematics at their half steps, the neighbour list with its contact history and the
// reference positions of the rebuild criterion, bonds, walls, clock, cracks), so that
// save → load → continue reproduces the uninterrupted run bit for bit. Derived arrays
// (stiffnesses, CSR indices) are rebuilt from the model on load.
//
// Layout of group G (default "dem_state"), n particles, m neighbour pairs, b bonds, c cracks:
//   G/particles/{position, reference_position} (n×3) [m], velocity (n×3) [m s^-1],
//     angular_velocity (n×3) [rad s^-1], {force, external_force} (n×3) [N], torque (n×3) [N m]
//   G/bonds/broken (b) [-], G/bonds/rest_penetration (b) [m]
//   G/contacts/{i, j, bond} (m) int32, flags (m) uint8, shear_force (m×3) [N],
//     rest_penetration (m) [m], plastic_penetration (m) [m] (optional on load: 0),
//     normal_force (m) [N], force (m×3) [N], torque_j (m×3) [N m]
//   G/walls/mode (6) uint8 (0 off, 1 fixed, 2 velocity, 3 stress), position (6) [m],
//     velocity (6) [m s^-1], target_stress (6) [Pa], force (6) [N], stiffness (6) [N m^-1],
//     n_contacts (6), elastic_energy (6) [J]; order xmin, xmax, ymin, ymax, zmin, zmax
//   G/cracks/{time [s], step, stage, point (c×3) [m], normal (c×3), mode (0 tensile,
//     1 shear), area [m^2], material, aggregate, i, j, bond}
//   attributes of G: n_particles, n_bonds, time_s, step, dt_s, stage, neighbours_valid,
//     n_neighbour_rebuilds
#include <sstream>

#include "dem/dem_internal.hpp"
#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"

namespace drilos::core {
namespace {

void write_vec3(h5::File& f, const std::string& name, const std::vector<Vec3>& v, const char* unit) {
  f.write<double>(name, v.empty() ? nullptr : v.data()->data(), {v.size(), 3}, unit);
}

std::vector<Vec3> read_vec3(const h5::File& f, const std::string& name, std::size_t expected) {
  h5::Shape shape;
  const std::vector<double> flat = f.read<double>(name, &shape);
  if (shape.size() != 2 || shape[0] != expected || shape[1] != 3)
  {
    std::ostringstream found, want;
    found << "shape (";
    for (std::size_t d = 0; d < shape.size(); ++d) found << (d ? ", " : "") << shape[d];
    found << ")";
    want << "shape (" << expected << ", 3)";
    fail(f.path(), "dataset '" + name + "'", found.str(), want.str());
  }
  std::vector<Vec3> out(expected);
  for (std::size_t k = 0; k < expected; ++k) out[k] = Vec3(flat[3 * k], flat[3 * k + 1], flat[3 * k + 2]);
  return out;
}

template <class T>
std::vector<T> read_n(const h5::File& f, const std::string& name, std::size_t expected) {
  std::vector<T> v = f.read<T>(name);
  if (v.size() != expected)
    fail(f.path(), "dataset '" + name + "'", std::to_string(v.size()) + " values", std::to_string(expected));
  return v;
}

}  // namespace

void save_state(const State& s, h5::File& f, const std::string& g) {
  f.create_group(g);
  const std::string p = g + "/particles/";
  write_vec3(f, p + "position", s.position, "m");
  write_vec3(f, p + "reference_position", s.reference_position, "m");
  write_vec3(f, p + "velocity", s.velocity, "m s^-1");
  write_vec3(f, p + "angular_velocity", s.angular_velocity, "rad s^-1");
  write_vec3(f, p + "force", s.force, "N");
  write_vec3(f, p + "torque", s.torque, "N m");
  write_vec3(f, p + "external_force", s.external_force, "N");
  f.write(g + "/bonds/broken", s.bond_broken, "");
  f.write(g + "/bonds/rest_penetration", s.bond_rest_penetration, "m");
  const Contacts& c = s.contacts;
  const std::string k = g + "/contacts/";
  f.write(k + "i", c.i);
  f.write(k + "j", c.j);
  f.write(k + "bond", c.bond);
  f.write(k + "flags", c.flags);
  write_vec3(f, k + "shear_force", c.shear_force, "N");
  f.write(k + "rest_penetration", c.rest_penetration, "m");
  f.write(k + "plastic_penetration", c.plastic_penetration, "m");
  f.write(k + "normal_force", c.normal_force, "N");
  write_vec3(f, k + "force", c.force, "N");
  write_vec3(f, k + "torque_j", c.torque_j, "N m");
  std::vector<std::uint8_t> mode(6);
  std::vector<double> pos(6), vel(6), target(6), force(6), stiff(6), energy(6);
  std::vector<std::int32_t> nc(6);
  for (std::size_t w = 0; w < 6; ++w) {
    mode[w] = static_cast<std::uint8_t>(s.walls[w].mode);
    pos[w] = s.walls[w].position_m;
    vel[w] = s.walls[w].velocity_m_s;
    target[w] = s.walls[w].target_stress_Pa;
    force[w] = s.walls[w].force_N;
    stiff[w] = s.walls[w].stiffness_N_m;
    energy[w] = s.walls[w].elastic_energy_J;
    nc[w] = s.walls[w].n_contacts;
  }
  const std::string w = g + "/walls/";
  f.write(w + "mode", mode);
  f.write(w + "position", pos, "m");
  f.write(w + "velocity", vel, "m s^-1");
  f.write(w + "target_stress", target, "Pa");
  f.write(w + "force", force, "N");
  f.write(w + "stiffness", stiff, "N m^-1");
  f.write(w + "n_contacts", nc);
  f.write(w + "elastic_energy", energy, "J");
  // Cracks as columns
  const std::size_t nc_ = s.cracks.size();
  std::vector<double> time(nc_), area(nc_);
  std::vector<std::int64_t> step(nc_);
  std::vector<std::int32_t> stage(nc_), mat(nc_), agg(nc_), ci(nc_), cj(nc_), cb(nc_);
  std::vector<std::uint8_t> cmode(nc_);
  std::vector<Vec3> point(nc_), normal(nc_);
  for (std::size_t q = 0; q < nc_; ++q) {
    const CrackRecord& r = s.cracks[q];
    time[q] = r.time_s;
    step[q] = r.step;
    stage[q] = r.stage;
    point[q] = r.point;
    normal[q] = r.normal;
    cmode[q] = static_cast<std::uint8_t>(r.mode);
    area[q] = r.area_m2;
    mat[q] = r.material;
    agg[q] = r.aggregate;
    ci[q] = r.i;
    cj[q] = r.j;
    cb[q] = r.bond;
  }
  const std::string cr = g + "/cracks/";
  f.write(cr + "time", time, "s");
  f.write(cr + "step", step);
  f.write(cr + "stage", stage);
  write_vec3(f, cr + "point", point, "m");
  write_vec3(f, cr + "normal", normal, "");
  f.write(cr + "mode", cmode);
  f.write(cr + "area", area, "m^2");
  f.write(cr + "material", mat);
  f.write(cr + "aggregate", agg);
  f.write(cr + "i", ci);
  f.write(cr + "j", cj);
  f.write(cr + "bond", cb);
  // Clock and sizes
  f.set_attr(g, "n_particles", static_cast<std::int64_t>(s.position.size()));
  f.set_attr(g, "n_bonds", static_cast<std::int64_t>(s.bond_broken.size()));
  f.set_attr(g, "time_s", s.time_s);
  f.set_attr(g, "step", s.step);
  f.set_attr(g, "dt_s", s.dt_s);
  f.set_attr(g, "stage", static_cast<std::int64_t>(s.stage));
  f.set_attr(g, "neighbours_valid", static_cast<std::int64_t>(s.neighbours_valid));
  f.set_attr(g, "n_neighbour_rebuilds", s.n_neighbour_rebuilds);
}

void save_state(const State& s, const std::filesystem::path& path, const std::string& group) {
  AtomicFile out(path);
  {
    h5::File f = h5::File::create(out.temp_path());
    save_state(s, f, group);
  }
  out.commit();
}

State load_state(const Model& model, const h5::File& f, const std::string& g) {
  if (!f.exists(g)) fail(f.path(), "group '" + g + "'", "missing", "a DEM state saved by save_state");
  const std::size_t n = model.n_particles, nb = model.n_bonds();
  const auto n_file = static_cast<std::size_t>(f.attr_int(g, "n_particles"));
  const auto nb_file = static_cast<std::size_t>(f.attr_int(g, "n_bonds"));
  if (n_file != n) fail(f.path(), g + " n_particles", std::to_string(n_file), std::to_string(n) + " (the model's)");
  if (nb_file != nb) fail(f.path(), g + " n_bonds", std::to_string(nb_file), std::to_string(nb) + " (the model's)");
  State s;
  detail::size_buffers(model, s);
  const std::string p = g + "/particles/";
  s.position = read_vec3(f, p + "position", n);
  s.reference_position = read_vec3(f, p + "reference_position", n);
  s.velocity = read_vec3(f, p + "velocity", n);
  s.angular_velocity = read_vec3(f, p + "angular_velocity", n);
  s.force = read_vec3(f, p + "force", n);
  s.torque = read_vec3(f, p + "torque", n);
  s.external_force = read_vec3(f, p + "external_force", n);
  s.bond_broken = read_n<std::uint8_t>(f, g + "/bonds/broken", nb);
  s.bond_rest_penetration = read_n<double>(f, g + "/bonds/rest_penetration", nb);
  // Contacts, checked against the model
  const std::string k = g + "/contacts/";
  Contacts& c = s.contacts;
  c.i = f.read<std::int32_t>(k + "i");
  const std::size_t m = c.i.size();
  c.j = read_n<std::int32_t>(f, k + "j", m);
  c.bond = read_n<std::int32_t>(f, k + "bond", m);
  c.flags = read_n<std::uint8_t>(f, k + "flags", m);
  c.shear_force = read_vec3(f, k + "shear_force", m);
  c.rest_penetration = read_n<double>(f, k + "rest_penetration", m);
  // (states written before the plastic law have none: every contact elastic, Dp = 0)
  c.plastic_penetration = f.exists(k + "plastic_penetration") ? read_n<double>(f, k + "plastic_penetration", m)
                                                              : std::vector<double>(m, 0.0);
  for (std::size_t q = 0; q < m; ++q) {
    const bool ok = c.i[q] >= 0 && c.j[q] > c.i[q] && static_cast<std::size_t>(c.j[q]) < n &&
                    (q == 0 || c.i[q] > c.i[q - 1] || (c.i[q] == c.i[q - 1] && c.j[q] > c.j[q - 1])) &&
                    c.bond[q] >= -1 && c.bond[q] < static_cast<std::int32_t>(nb) &&
                    (c.bond[q] < 0 || (model.bond_i[static_cast<std::size_t>(c.bond[q])] == c.i[q] &&
                                       model.bond_j[static_cast<std::size_t>(c.bond[q])] == c.j[q]));
    if (!ok)
      fail(f.path(), "dataset '" + k + "i/j/bond' entry " + std::to_string(q),
           "pair (" + std::to_string(c.i[q]) + ", " + std::to_string(c.j[q]) + ") bond " + std::to_string(c.bond[q]),
           "sorted pairs i < j < " + std::to_string(n) + " matching the model's bonds");
  }
  detail::finish_contacts(model, c);
  c.normal_force = read_n<double>(f, k + "normal_force", m);
  c.force = read_vec3(f, k + "force", m);
  c.torque_j = read_vec3(f, k + "torque_j", m);
  // Walls
  const std::string w = g + "/walls/";
  const auto mode = read_n<std::uint8_t>(f, w + "mode", 6);
  const auto pos = read_n<double>(f, w + "position", 6);
  const auto vel = read_n<double>(f, w + "velocity", 6);
  const auto target = read_n<double>(f, w + "target_stress", 6);
  const auto force = read_n<double>(f, w + "force", 6);
  const auto stiff = read_n<double>(f, w + "stiffness", 6);
  const auto nwc = read_n<std::int32_t>(f, w + "n_contacts", 6);
  const auto energy = read_n<double>(f, w + "elastic_energy", 6);
  for (std::size_t q = 0; q < 6; ++q) {
    if (mode[q] > 3) fail(f.path(), "dataset '" + w + "mode' entry " + std::to_string(q), std::to_string(mode[q]), "0..3");
    Wall& wall = s.walls[q];
    wall.mode = static_cast<WallMode>(mode[q]);
    wall.position_m = pos[q];
    wall.velocity_m_s = vel[q];
    wall.target_stress_Pa = target[q];
    wall.force_N = force[q];
    wall.stiffness_N_m = stiff[q];
    wall.n_contacts = nwc[q];
    wall.elastic_energy_J = energy[q];
  }
  // Cracks
  const std::string cr = g + "/cracks/";
  const auto time = f.read<double>(cr + "time");
  const std::size_t ncr = time.size();
  const auto step = read_n<std::int64_t>(f, cr + "step", ncr);
  const auto stage = read_n<std::int32_t>(f, cr + "stage", ncr);
  const auto point = read_vec3(f, cr + "point", ncr);
  const auto normal = read_vec3(f, cr + "normal", ncr);
  const auto cmode = read_n<std::uint8_t>(f, cr + "mode", ncr);
  const auto area = read_n<double>(f, cr + "area", ncr);
  const auto mat = read_n<std::int32_t>(f, cr + "material", ncr);
  const auto agg = read_n<std::int32_t>(f, cr + "aggregate", ncr);
  const auto ci = read_n<std::int32_t>(f, cr + "i", ncr);
  const auto cj = read_n<std::int32_t>(f, cr + "j", ncr);
  const auto cb = read_n<std::int32_t>(f, cr + "bond", ncr);
  s.cracks.reserve(std::max(ncr, nb / 4 + 16));
  for (std::size_t q = 0; q < ncr; ++q) {
    CrackRecord r;
    r.time_s = time[q];
    r.step = step[q];
    r.stage = stage[q];
    r.point = point[q];
    r.normal = normal[q];
    r.mode = cmode[q] == 0 ? CrackMode::kTensile : CrackMode::kShear;
    r.area_m2 = area[q];
    r.material = mat[q];
    r.aggregate = agg[q];
    r.i = ci[q];
    r.j = cj[q];
    r.bond = cb[q];
    s.cracks.push_back(r);
  }
  // Clock
  s.time_s = f.attr_double(g, "time_s");
  s.step = f.attr_int(g, "step");
  s.dt_s = f.attr_double(g, "dt_s");
  s.stage = static_cast<std::int32_t>(f.attr_int(g, "stage"));
  s.neighbours_valid = f.attr_int(g, "neighbours_valid") != 0;
  s.n_neighbour_rebuilds = f.attr_int(g, "n_neighbour_rebuilds");
  return s;
}

State load_state(const Model& model, const std::filesystem::path& path, const std::string& group) {
  const h5::File f = h5::File::open(path);
  return load_state(model, f, group);
}

}  // namespace drilos::core
