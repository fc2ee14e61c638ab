// run.h5 / curve.csv / checkpoint step tables. One column table drives all three, so a
// quantity is named, unit-tagged and round-tripped in one place.
#include "run_file.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"

namespace drilos::core::runfile {
namespace {

struct RealColumn {
  const char* name;
  const char* unit;
  std::function<double&(StepRecord&)> ref;
  bool in_csv;
};
struct IntColumn {
  const char* name;
  const char* unit;
  std::function<std::int64_t&(StepRecord&)> ref;
  bool in_csv;
  bool optional = false;  // absent from files written before it existed: read as 0
};

const std::vector<RealColumn>& real_columns() {
  static const std::vector<RealColumn> cols = {
      {"pc", "Pa", [](StepRecord& r) -> double& { return r.pc; }, true},
      {"saturation", "1", [](StepRecord& r) -> double& { return r.saturation; }, true},
      {"strain", "1", [](StepRecord& r) -> double& { return r.strain; }, true},
      {"height", "m", [](StepRecord& r) -> double& { return r.height; }, true},
      {"porosity", "1", [](StepRecord& r) -> double& { return r.porosity; }, true},
      {"crack_area_new", "m2", [](StepRecord& r) -> double& { return r.crack_area_new; }, true},
      {"crack_area_cum", "m2", [](StepRecord& r) -> double& { return r.crack_area_cum; }, true},
      {"speed_mean", "m/s", [](StepRecord& r) -> double& { return r.speed_mean; }, true},
      {"speed_std", "m/s", [](StepRecord& r) -> double& { return r.speed_std; }, true},
      {"unbalanced_ratio", "1", [](StepRecord& r) -> double& { return r.unbalanced_ratio; }, true},
      {"max_force_ratio", "1", [](StepRecord& r) -> double& { return r.max_force_ratio; }, true},
      {"bridge_force", "N", [](StepRecord& r) -> double& { return r.bridge_force; }, true},
      {"permeability", "m2", [](StepRecord& r) -> double& { return r.permeability; }, true},
      {"tortuosity", "1", [](StepRecord& r) -> double& { return r.tortuosity; }, true},
      {"section_inter_area", "m2", [](StepRecord& r) -> double& { return r.section_inter_area; }, true},
      {"time", "s", [](StepRecord& r) -> double& { return r.time_s; }, true},
      {"strain_surface", "1", [](StepRecord& r) -> double& { return r.strain_surface; }, true},
      {"strain_laser", "1", [](StepRecord& r) -> double& { return r.strain_laser; }, true},
      {"strain_slab", "1", [](StepRecord& r) -> double& { return r.strain_slab; }, true},
      {"strain_interface", "1", [](StepRecord& r) -> double& { return r.strain_interface; }, true},
      {"strain_matrix", "1", [](StepRecord& r) -> double& { return r.strain_matrix; }, true},
      {"saturation_slab", "1", [](StepRecord& r) -> double& { return r.saturation_slab; }, true},
      {"interface_stress", "Pa", [](StepRecord& r) -> double& { return r.interface_stress; }, true},
      {"fluid_force_x", "N", [](StepRecord& r) -> double& { return r.fluid_force.x(); }, false},
      {"fluid_force_y", "N", [](StepRecord& r) -> double& { return r.fluid_force.y(); }, false},
      {"fluid_force_z", "N", [](StepRecord& r) -> double& { return r.fluid_force.z(); }, false},
      {"wall_force_xmin", "N", [](StepRecord& r) -> double& { return r.wall_force[0]; }, false},
      {"wall_force_xmax", "N", [](StepRecord& r) -> double& { return r.wall_force[1]; }, false},
      {"wall_force_ymin", "N", [](StepRecord& r) -> double& { return r.wall_force[2]; }, false},
      {"wall_force_ymax", "N", [](StepRecord& r) -> double& { return r.wall_force[3]; }, false},
      {"wall_force_zmin", "N", [](StepRecord& r) -> double& { return r.wall_force[4]; }, false},
      {"wall_force_zmax", "N", [](StepRecord& r) -> double& { return r.wall_force[5]; }, false},
      {"wall_time_network", "s", [](StepRecord& r) -> double& { return r.t_triangulation; }, false},
      {"wall_time_invasion", "s", [](StepRecord& r) -> double& { return r.t_invasion; }, false},
      {"wall_time_forces", "s", [](StepRecord& r) -> double& { return r.t_forces; }, false},
      {"wall_time_dem", "s", [](StepRecord& r) -> double& { return r.t_dem; }, false},
      {"wall_time_observe", "s", [](StepRecord& r) -> double& { return r.t_observe; }, false},
  };
  return cols;
}

const std::vector<IntColumn>& int_columns() {
  static const std::vector<IntColumn> cols = {
      {"step", "1", [](StepRecord& r) -> std::int64_t& { return r.step; }, false},
      {"cracks_new_tensile_matrix", "1", [](StepRecord& r) -> std::int64_t& { return r.cracks_new[0]; }, true},
      {"cracks_new_tensile_coating", "1", [](StepRecord& r) -> std::int64_t& { return r.cracks_new[1]; }, true},
      {"cracks_new_shear_matrix", "1", [](StepRecord& r) -> std::int64_t& { return r.cracks_new[2]; }, true},
      {"cracks_new_shear_coating", "1", [](StepRecord& r) -> std::int64_t& { return r.cracks_new[3]; }, true},
      {"cracks_cum_tensile_matrix", "1", [](StepRecord& r) -> std::int64_t& { return r.cracks_cum[0]; }, true},
      {"cracks_cum_tensile_coating", "1", [](StepRecord& r) -> std::int64_t& { return r.cracks_cum[1]; }, true},
      {"cracks_cum_shear_matrix", "1", [](StepRecord& r) -> std::int64_t& { return r.cracks_cum[2]; }, true},
      {"cracks_cum_shear_coating", "1", [](StepRecord& r) -> std::int64_t& { return r.cracks_cum[3]; }, true},
      {"equilibrium_steps", "1", [](StepRecord& r) -> std::int64_t& { return r.equilibrium_steps; }, true},
      {"network_updates", "1", [](StepRecord& r) -> std::int64_t& { return r.network_updates; }, true},
      {"network_rebuilds", "1", [](StepRecord& r) -> std::int64_t& { return r.network_rebuilds; }, false, true},
      {"n_invaded", "1", [](StepRecord& r) -> std::int64_t& { return r.n_invaded; }, true},
      {"n_trapped_water", "1", [](StepRecord& r) -> std::int64_t& { return r.n_trapped_water; }, true},
      {"n_bridges", "1", [](StepRecord& r) -> std::int64_t& { return r.n_bridges; }, true},
      {"n_textural_pores", "1", [](StepRecord& r) -> std::int64_t& { return r.n_textural_pores; }, false, true},
      {"n_textural_throats", "1", [](StepRecord& r) -> std::int64_t& { return r.n_textural_throats; }, false, true},
  };
  return cols;
}

}  // namespace

void write_steps(h5::File& f, const std::string& group, const std::vector<StepRecord>& steps) {
  f.create_group(group);
  std::vector<StepRecord> rows = steps;  // columns are read through mutable references
  std::vector<double> vd(rows.size());
  for (const auto& c : real_columns()) {
    for (std::size_t k = 0; k < rows.size(); ++k) vd[k] = c.ref(rows[k]);
    f.write<double>(group + "/" + c.name, vd, c.unit);
  }
  std::vector<std::int64_t> vi(rows.size());
  for (const auto& c : int_columns()) {
    for (std::size_t k = 0; k < rows.size(); ++k) vi[k] = c.ref(rows[k]);
    f.write<std::int64_t>(group + "/" + c.name, vi, c.unit);
  }
  std::vector<std::uint8_t> vb(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) vb[k] = rows[k].converged ? 1 : 0;
  f.write<std::uint8_t>(group + "/converged", vb, "1");
  for (std::size_t k = 0; k < rows.size(); ++k) vb[k] = rows[k].breakthrough ? 1 : 0;
  f.write<std::uint8_t>(group + "/breakthrough", vb, "1");
}

std::vector<StepRecord> read_steps(const h5::File& f, const std::string& group) {
  const auto n = f.shape(group + "/pc").at(0);
  std::vector<StepRecord> rows(n);
  for (const auto& c : real_columns()) {
    const auto v = f.read<double>(group + "/" + c.name);
    if (v.size() != n) fail(f.path(), group + "/" + c.name, std::to_string(v.size()) + " rows", std::to_string(n));
    for (std::size_t k = 0; k < n; ++k) c.ref(rows[k]) = v[k];
  }
  for (const auto& c : int_columns()) {
    if (c.optional && !f.exists(group + "/" + c.name)) continue;  // (rows keep 0)
    const auto v = f.read<std::int64_t>(group + "/" + c.name);
    if (v.size() != n) fail(f.path(), group + "/" + c.name, std::to_string(v.size()) + " rows", std::to_string(n));
    for (std::size_t k = 0; k < n; ++k) c.ref(rows[k]) = v[k];
  }
  const auto conv = f.read<std::uint8_t>(group + "/converged");
  const auto brk = f.read<std::uint8_t>(group + "/breakthrough");
  for (std::size_t k = 0; k < n; ++k) {
    rows[k].converged = conv.at(k) != 0;
    rows[k].breakthrough = brk.at(k) != 0;
  }
  return rows;
}

void write_run_h5(const std::filesystem::path& path, const std::vector<StepRecord>& steps,
                  const RunMeta& meta) {
  AtomicFile out(path);
  {
    auto f = h5::File::create(out.temp_path());
    // Per pressure step
    write_steps(f, "steps", steps);
    f.set_attr("steps", "description",
               "one row per finished capillary-pressure step; cracks by mode (tensile, shear) and "
               "material (matrix, coating); wall_force = compressive force of the particles on "
               "each wall; fluid_force = sum of fluid and bridge forces on the particles");
    // Per run: throat radius classes of the initial network (seed Fig. 6)
    std::vector<std::int64_t> cc(meta.throat_class_count.begin(), meta.throat_class_count.end());
    f.write<std::int64_t>("run/throat_class_count", cc, "1");
    std::int64_t total = 0;
    for (auto c : cc) total += c;
    std::vector<double> fr(4, 0.0);
    for (std::size_t k = 0; k < 4; ++k) fr[k] = total ? static_cast<double>(cc[k]) / static_cast<double>(total) : 0.0;
    f.write<double>("run/throat_class_fraction", fr, "1");
    f.set_attr("run/throat_class_count", "classes",
               "P1 r > 1e-4 m; P2 1e-5 < r <= 1e-4; P3 1.3e-6 < r <= 1e-5; P4 r <= 1.3e-6 (inscribed "
               "throat radius, interior and boundary throats, initial network)");
    std::vector<double> h0 = {meta.initial_height};
    f.write<double>("run/initial_height", h0, "m");
    // Provenance
    f.set_attr("/", "program", "drilos-simulate");
    f.set_attr("/", "version", meta.version);
    f.set_attr("/", "packing_file", meta.packing_source);
    f.set_attr("/", "packing_hash", meta.packing_hash);
    f.set_attr("/", "packing_preset", meta.packing_preset);
    f.set_attr("/", "seed", static_cast<std::int64_t>(meta.packing_seed));
    f.set_attr("/", "n_particles", meta.n_particles);
    f.set_attr("/", "n_bonds", meta.n_bonds);
    f.set_attr("/", "n_pc_steps", meta.n_pc_steps);
    f.set_attr("/", "settle_steps", meta.settle_steps);
    f.set_attr("/", "settle_converged", static_cast<std::int64_t>(meta.settle_converged ? 1 : 0));
    f.write<std::int64_t>("run/settle_cracks",
                          std::vector<std::int64_t>(meta.settle_cracks.begin(), meta.settle_cracks.end()), "1");
    f.set_attr("run/settle_cracks", "description",
               "bonds broken while the sample settled under gravity before the first pressure step "
               "(tensile matrix, tensile coating, shear matrix, shear coating); included in every "
               "step's cracks_cum");
    f.write<double>("run/settle_crack_area", std::vector<double>{meta.settle_crack_area}, "m2");
    f.set_attr("/", "mode", meta.rigid ? "rigid" : "coupled");
    f.set_attr("/", "completed", static_cast<std::int64_t>(meta.completed ? 1 : 0));
    f.set_attr("/", "observables_module", static_cast<std::int64_t>(meta.observables ? 1 : 0));
    f.set_attr("/", "settings_toml", meta.settings_toml);
  }
  out.commit();
}

std::string curve_csv(const std::vector<StepRecord>& steps) {
  std::ostringstream o;
  // Header: name [unit]
  bool first = true;
  for (const auto& c : real_columns()) {
    if (!c.in_csv) continue;
    o << (first ? "" : ",") << c.name << " [" << c.unit << "]";
    first = false;
  }
  for (const auto& c : int_columns())
    if (c.in_csv) o << "," << c.name << " [" << c.unit << "]";
  o << ",converged [1]\n";
  std::vector<StepRecord> rows = steps;
  char buf[64];
  for (auto& r : rows) {
    first = true;
    for (const auto& c : real_columns()) {
      if (!c.in_csv) continue;
      std::snprintf(buf, sizeof buf, "%.10g", c.ref(r));
      o << (first ? "" : ",") << buf;
      first = false;
    }
    for (const auto& c : int_columns())
      if (c.in_csv) o << "," << c.ref(r);
    o << "," << (r.converged ? 1 : 0) << "\n";
  }
  return o.str();
}

}  // namespace drilos::core::runfile
