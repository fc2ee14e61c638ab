// SimulationSettings from TOML ([drainage], [dem], [materials.*]), validation, and back to
// TOML text for provenance.
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <sstream>
#include <utility>
#include <string>

#include "drilos/base/error.hpp"
#include "drilos/base/toml_config.hpp"
#include "drilos/core/drainage_run.hpp"

namespace drilos::core {
namespace {

constexpr const char* kFaceNames[6] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
constexpr const char* kMaterialNames[2] = {"matrix", "coating"};

std::int64_t get_int(const ConfigTable& t, const std::string& key, std::int64_t fallback,
                     std::int64_t min_value) {
  const std::int64_t v = t.get<std::int64_t>(key, fallback);
  if (v < min_value) t.fail(key, std::to_string(v), "an integer ≥ " + std::to_string(min_value));
  return v;
}

double get_positive(const ConfigTable& t, const std::string& key, double fallback) {
  const double v = t.get(key, fallback);
  if (!(v > 0.0) || !std::isfinite(v)) t.fail(key, std::to_string(v), "a finite number > 0");
  return v;
}

void read_material(const ConfigTable& m, MaterialParams& p) {
  p.young_Pa = get_positive(m, "young", p.young_Pa);
  p.bond_strength_Pa = get_positive(m, "bond_strength", p.bond_strength_Pa);
  if (m.has("cohesion")) p.cohesion_Pa = m.get("cohesion", 0.0);
  p.stiffness_ratio = get_positive(m, "stiffness_ratio", p.stiffness_ratio);
  p.friction_deg = m.get("friction_deg", p.friction_deg);
  if (m.has("residual_friction_deg")) p.residual_friction_deg = m.get("residual_friction_deg", 0.0);
  p.density_kg_m3 = get_positive(m, "density", p.density_kg_m3);
  p.weibull_shape = get_positive(m, "weibull_shape", p.weibull_shape);
  p.cohesive = m.get<bool>("cohesive", p.cohesive);
}

std::int32_t read_face(const ConfigTable& t, const std::string& key, std::int32_t fallback) {
  const std::string name = t.get<std::string>(key, fallback >= 0 && fallback < 6 ? kFaceNames[fallback] : "");
  for (std::int32_t f = 0; f < 6; ++f)
    if (name == kFaceNames[f]) return f;
  t.fail(key, "'" + name + "'", "one of xmin, xmax, ymin, ymax, zmin, zmax");
}

// A list of face names (or one name, the older single-face keys) as a face_bit() mask.
std::uint8_t read_faces(const ConfigTable& t, const std::string& list_key, const std::string& one_key,
                        std::uint8_t fallback) {
  if (t.has(list_key) && t.has(one_key))
    t.fail(one_key, "both " + one_key + " and " + list_key, "one of them (" + list_key + " = [\"…\"])");
  if (t.has(one_key)) return face_bit(read_face(t, one_key, -1));
  if (!t.has(list_key)) return fallback;
  std::uint8_t mask = 0;
  for (const std::string& name : t.require<std::vector<std::string>>(list_key)) {
    std::int32_t f = -1;
    for (std::int32_t k = 0; k < 6; ++k)
      if (name == kFaceNames[k]) f = k;
    if (f < 0) t.fail(list_key, "'" + name + "'", "face names among xmin, xmax, ymin, ymax, zmin, zmax");
    if (mask & face_bit(f)) t.fail(list_key, "'" + name + "' twice", "each face once");
    mask = static_cast<std::uint8_t>(mask | face_bit(f));
  }
  if (mask == 0) t.fail(list_key, "an empty list", "at least one face");
  return mask;
}

const char* wall_throat_radius_name(WallThroatRadius w) {
  return w == WallThroatRadius::inscribed ? "inscribed" : "ms_p";
}

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // keep it a TOML float
  return s;
}

}  // namespace

std::int32_t face_from_name(const std::string& name, const std::string& where) {
  for (std::int32_t f = 0; f < 6; ++f)
    if (name == kFaceNames[f]) return f;
  fail("", where, "'" + name + "'", "one of xmin, xmax, ymin, ymax, zmin, zmax");
}

std::string face_name(std::int32_t face) {
  return face >= 0 && face < 6 ? kFaceNames[face] : "none";
}

std::string lateral_name(LateralBoundary b) { return b == LateralBoundary::kMembrane ? "membrane" : "fixed"; }
std::string strain_name(StrainObservable o) { return o == StrainObservable::kLaser ? "laser" : "surface"; }

std::uint8_t face_mask_from_names(const std::string& names, const std::string& where) {
  std::uint8_t mask = 0;
  std::size_t start = 0;
  while (start <= names.size()) {
    const std::size_t end = std::min(names.find(',', start), names.size());
    const std::string name = names.substr(start, end - start);
    mask = static_cast<std::uint8_t>(mask | face_bit(face_from_name(name, where)));
    start = end + 1;
  }
  return mask;
}

std::string face_mask_names(std::uint8_t mask) {
  std::string out;
  for (std::int32_t f = 0; f < 6; ++f) {
    if (!(mask & face_bit(f))) continue;
    if (!out.empty()) out.push_back(',');
    out.append(kFaceNames[f]);
  }
  return out;
}

void read_simulation_settings(ConfigFile& doc, SimulationSettings& s) {
  // [drainage]: invasion, equilibrium, bridges, observables, frames
  const ConfigTable d = doc.table("drainage");
  s.drainage.surface_tension = get_positive(d, "surface_tension", s.drainage.surface_tension);
  if (d.has("pc_steps") && (d.has("pc_first") || d.has("pc_last") || d.has("pc_step")))
    d.fail("pc_steps", "both pc_steps and pc_first/pc_last/pc_step",
           "either an explicit list or a range");
  if (d.has("pc_steps")) {
    s.drainage.pc_steps = d.require<std::vector<double>>("pc_steps");
  } else if (d.has("pc_first") || d.has("pc_last") || d.has("pc_step")) {
    const double first = get_positive(d, "pc_first", 50.0);
    const double last = get_positive(d, "pc_last", 10000.0);
    const double step = get_positive(d, "pc_step", 50.0);
    if (last < first) d.fail("pc_last", fmt(last), "pc_last ≥ pc_first = " + fmt(first));
    s.drainage.pc_steps = DrainageSettings::default_pc_steps(first, last, step);
  }
  s.drainage.air_faces = read_faces(d, "air_faces", "air_face", s.drainage.air_faces);
  s.drainage.water_faces = read_faces(d, "water_faces", "water_face", s.drainage.water_faces);
  const std::string lateral = d.get<std::string>("lateral", lateral_name(s.lateral));
  if (lateral == "fixed") s.lateral = LateralBoundary::kFixed;
  else if (lateral == "membrane") s.lateral = LateralBoundary::kMembrane;
  else d.fail("lateral", "'" + lateral + "'", "'fixed' (rigid side walls) or 'membrane' (unconfined sides)");
  const std::string strain = d.get<std::string>("strain", strain_name(s.strain));
  if (strain == "surface") s.strain = StrainObservable::kSurface;
  else if (strain == "laser") s.strain = StrainObservable::kLaser;
  else d.fail("strain", "'" + strain + "'", "'surface' (whole top face) or 'laser' (laser lines)");
  s.surface_grid = static_cast<int>(get_int(d, "surface_grid", s.surface_grid, 1));
  s.surface_fraction = get_positive(d, "surface_fraction", s.surface_fraction);
  if (s.surface_fraction > 1.0) d.fail("surface_fraction", fmt(s.surface_fraction), "a fraction in (0, 1]");
  s.drainage.boundary_pores_in_saturation =
      d.get<bool>("boundary_pores_in_saturation", s.drainage.boundary_pores_in_saturation);
  s.drainage.trapping = d.get<bool>("trapping", s.drainage.trapping);
  s.textural.enabled = d.get<bool>("textural_pores", s.textural.enabled);
  s.textural.coarse_diameter_m = get_positive(d, "textural_coarse_diameter", s.textural.coarse_diameter_m);
  s.textural.fine_diameter_m = get_positive(d, "textural_fine_diameter", s.textural.fine_diameter_m);
  s.textural.coating_diameter_m = get_positive(d, "textural_coating_diameter", s.textural.coating_diameter_m);
  s.equilibrium_tolerance = d.get("equilibrium_tolerance", s.equilibrium_tolerance);
  if (!(s.equilibrium_tolerance >= 0.0))
    d.fail("equilibrium_tolerance", fmt(s.equilibrium_tolerance), "a number ≥ 0");
  s.equilibrium_check_interval = get_int(d, "equilibrium_check_interval", s.equilibrium_check_interval, 1);
  s.equilibrium_max_steps = get_int(d, "equilibrium_max_steps", s.equilibrium_max_steps, 0);
  s.equilibrium_min_steps = get_int(d, "equilibrium_min_steps", s.equilibrium_min_steps, 0);
  s.equilibrium_max_force_ratio = d.get("equilibrium_max_force_ratio", s.equilibrium_max_force_ratio);
  if (!(s.equilibrium_max_force_ratio > 0.0))
    d.fail("equilibrium_max_force_ratio", fmt(s.equilibrium_max_force_ratio), "a number > 0 (inf: no bound)");
  s.fluid_update_displacement = d.get("fluid_update_displacement", s.fluid_update_displacement);
  if (!(s.fluid_update_displacement >= 0.0) || !std::isfinite(s.fluid_update_displacement))
    d.fail("fluid_update_displacement", fmt(s.fluid_update_displacement), "a fraction of the radius ≥ 0 (0: forces constant)");
  s.fluid_retriangulate_displacement = d.get("fluid_retriangulate_displacement", s.fluid_retriangulate_displacement);
  s.fluid_geometry_tolerance = d.get("fluid_geometry_tolerance", s.fluid_geometry_tolerance);
  s.fluid_retriangulate_rattler_displacement =
      d.get("fluid_retriangulate_rattler_displacement", s.fluid_retriangulate_rattler_displacement);
  s.rigid = d.get<bool>("rigid", s.rigid);
  s.settle = d.get<bool>("settle", s.settle);
  s.retriangulate = d.get<bool>("retriangulate", s.retriangulate);
  s.bridges = d.get<bool>("bridges", s.bridges);
  const std::string law = d.get<std::string>(
      "bridge_law", s.bridge_law == BridgeLaw::toroidal ? "toroidal" : "laplace_young");
  if (law == "laplace_young") s.bridge_law = BridgeLaw::laplace_young;
  else if (law == "toroidal") s.bridge_law = BridgeLaw::toroidal;
  else d.fail("bridge_law", "'" + law + "'", "'laplace_young' or 'toroidal'");
  const std::string wall = d.get<std::string>("wall_throat_radius", wall_throat_radius_name(s.wall_throat_radius));
  if (wall == "ms_p") s.wall_throat_radius = WallThroatRadius::ms_p;
  else if (wall == "inscribed") s.wall_throat_radius = WallThroatRadius::inscribed;
  else d.fail("wall_throat_radius", "'" + wall + "'", "'ms_p' or 'inscribed'");
  s.laser_points = static_cast<int>(get_int(d, "laser_points", s.laser_points, 1));
  s.laser_lines = static_cast<int>(get_int(d, "laser_lines", s.laser_lines, 1));
  s.permeability = d.get<bool>("permeability", s.permeability);
  s.tortuosity = d.get<bool>("tortuosity", s.tortuosity);
  s.section = d.get<bool>("section", s.section);
  s.section_pixel_m = get_positive(d, "section_pixel", s.section_pixel_m);
  if (d.has("frames")) {
    s.frames.clear();
    for (const double f : d.require<std::vector<double>>("frames")) {
      if (f < 0 || f != std::floor(f)) d.fail("frames", fmt(f), "pressure-step indices (integers ≥ 0)");
      s.frames.push_back(static_cast<std::int64_t>(f));
    }
  }
  s.frame_every = get_int(d, "frame_every", s.frame_every, 0);

  // [dem]: engine numerics
  const ConfigTable e = doc.table("dem");
  s.dem.local_damping = e.get("local_damping", s.dem.local_damping);
  s.dem.dt_safety = get_positive(e, "dt_safety", s.dem.dt_safety);
  s.dem.fixed_dt_s = e.get("fixed_dt", s.dem.fixed_dt_s);
  s.dem.density_scaling = get_positive(e, "density_scaling", s.dem.density_scaling);
  s.dem.rebond = e.get<bool>("rebond", s.dem.rebond);
  s.dem.match_matrix_time_step = e.get<bool>("match_matrix_time_step", s.dem.match_matrix_time_step);
  s.dem.unloading_stiffness_ratio = e.get("unloading_stiffness_ratio", s.dem.unloading_stiffness_ratio);
  if (!(s.dem.unloading_stiffness_ratio >= 1.0 && std::isfinite(s.dem.unloading_stiffness_ratio)))
    e.fail("unloading_stiffness_ratio", fmt(s.dem.unloading_stiffness_ratio), "a finite ratio >= 1 (1 = elastic JCFpm)");
  s.dem.n_threads = static_cast<int>(get_int(e, "threads", s.dem.n_threads, 0));
  s.dem.verlet_skin_ratio = get_positive(e, "verlet_skin_ratio", s.dem.verlet_skin_ratio);
  if (e.has("gravity")) {
    const auto g = e.require<std::vector<double>>("gravity");
    if (g.size() != 3) e.fail("gravity", std::to_string(g.size()) + " components", "[gx, gy, gz] in m s⁻²");
    s.dem.gravity_m_s2 = Vec3(g[0], g[1], g[2]);
  }

  // [materials.matrix], [materials.coating]: micro parameters (drilos-calibrate writes these)
  const ConfigTable m = doc.table("materials");
  for (std::size_t k = 0; k < 2; ++k) {
    if (s.materials.size() <= k) s.materials.push_back(MaterialParams{});
    read_material(m.sub(kMaterialNames[k]), s.materials[k]);
  }
}

SimulationSettings load_simulation_settings(const std::filesystem::path& path) {
  ConfigFile doc = ConfigFile::load(path);
  SimulationSettings s;
  read_simulation_settings(doc, s);
  doc.finish();
  validate(s);
  return s;
}

void validate(const SimulationSettings& s) {
  validate(s.drainage);  // γ, faces, pc list (the drainage module names the field)
  const auto bad = [](const std::string& key, const std::string& found, const std::string& expected) {
    fail("simulation settings", key, found, expected);
  };
  if (!(s.equilibrium_tolerance >= 0.0)) bad("equilibrium_tolerance", fmt(s.equilibrium_tolerance), "≥ 0");
  if (s.equilibrium_check_interval < 1)
    bad("equilibrium_check_interval", std::to_string(s.equilibrium_check_interval), "≥ 1");
  if (s.equilibrium_max_steps < s.equilibrium_min_steps)
    bad("equilibrium_max_steps", std::to_string(s.equilibrium_max_steps),
        "≥ equilibrium_min_steps = " + std::to_string(s.equilibrium_min_steps));
  if (!(s.equilibrium_max_force_ratio > 0.0))
    bad("equilibrium_max_force_ratio", fmt(s.equilibrium_max_force_ratio), "> 0 (inf: no bound)");
  if (!(s.fluid_update_displacement >= 0.0) || !std::isfinite(s.fluid_update_displacement))
    bad("fluid_update_displacement", fmt(s.fluid_update_displacement), "≥ 0 (0: forces constant)");
  if (!(s.fluid_retriangulate_displacement >= 0.0) || !std::isfinite(s.fluid_retriangulate_displacement))
    bad("fluid_retriangulate_displacement", fmt(s.fluid_retriangulate_displacement),
        "a finite fraction of the radius ≥ 0 (0: every force update triangulates afresh)");
  if (!(s.fluid_retriangulate_rattler_displacement >= 0.0) || !std::isfinite(s.fluid_retriangulate_rattler_displacement))
    bad("fluid_retriangulate_rattler_displacement", fmt(s.fluid_retriangulate_rattler_displacement),
        "a finite fraction of the radius ≥ 0 (at most fluid_retriangulate_displacement: no exception)");
  if (!(s.fluid_geometry_tolerance >= 0.0) ||
      !(s.fluid_geometry_tolerance < s.fluid_update_displacement || s.fluid_retriangulate_displacement == 0.0 ||
        s.fluid_update_displacement == 0.0))
    bad("fluid_geometry_tolerance", fmt(s.fluid_geometry_tolerance),
        "≥ 0 and below fluid_update_displacement = " + fmt(s.fluid_update_displacement));
  if (!(s.dem.unloading_stiffness_ratio >= 1.0) || !std::isfinite(s.dem.unloading_stiffness_ratio))
    bad("dem.unloading_stiffness_ratio", fmt(s.dem.unloading_stiffness_ratio), "a finite ratio ≥ 1 (1 = elastic JCFpm)");
  if (s.materials.size() < 2) bad("materials", std::to_string(s.materials.size()), "matrix and coating");
  for (std::size_t k = 0; k < s.materials.size(); ++k) {
    const std::string name = k < 2 ? kMaterialNames[k] : std::to_string(k);
    if (!(s.materials[k].young_Pa > 0.0) || !std::isfinite(s.materials[k].young_Pa))
      bad("materials." + name + ".young", fmt(s.materials[k].young_Pa), "a finite stiffness > 0 Pa");
    if (!(s.materials[k].bond_strength_Pa > 0.0) || !std::isfinite(s.materials[k].bond_strength_Pa))
      bad("materials." + name + ".bond_strength", fmt(s.materials[k].bond_strength_Pa),
          "a finite strength > 0 Pa");
  }
  if (s.wall_throat_radius != WallThroatRadius::ms_p && s.wall_throat_radius != WallThroatRadius::inscribed)
    bad("wall_throat_radius", std::to_string(static_cast<int>(s.wall_throat_radius)), "ms_p or inscribed");
  for (const auto& [key, d] : {std::pair{"textural_coarse_diameter", s.textural.coarse_diameter_m},
                               std::pair{"textural_fine_diameter", s.textural.fine_diameter_m},
                               std::pair{"textural_coating_diameter", s.textural.coating_diameter_m}})
    if (!(d > 0.0) || !std::isfinite(d)) bad(key, fmt(d), "a primary diameter > 0 m");
  if (s.laser_points < 1) bad("laser_points", std::to_string(s.laser_points), "≥ 1");
  if (s.laser_lines < 1) bad("laser_lines", std::to_string(s.laser_lines), "≥ 1");
  if (s.surface_grid < 1) bad("surface_grid", std::to_string(s.surface_grid), "≥ 1");
  if (!(s.surface_fraction > 0.0 && s.surface_fraction <= 1.0))
    bad("surface_fraction", fmt(s.surface_fraction), "a fraction in (0, 1]");
  if (!(s.section_pixel_m > 0.0)) bad("section_pixel", fmt(s.section_pixel_m), "> 0 m");
  for (const auto f : s.frames)
    if (f < 0) bad("frames", std::to_string(f), "pressure-step indices ≥ 0");
}

std::string settings_toml(const SimulationSettings& s) {
  std::ostringstream o;
  o << "[drainage]\n";
  o << "surface_tension = " << fmt(s.drainage.surface_tension) << "\n";
  o << "pc_steps = [";
  for (std::size_t k = 0; k < s.drainage.pc_steps.size(); ++k)
    o << (k ? ", " : "") << fmt(s.drainage.pc_steps[k]);
  o << "]\n";
  const auto face_list = [](std::uint8_t mask) {
    std::string out = "[";
    for (std::int32_t f = 0; f < 6; ++f) {
      if (!(mask & face_bit(f))) continue;
      if (out.size() > 1) out.append(", ");
      out.append("\"").append(kFaceNames[f]).append("\"");
    }
    return out.append("]");
  };
  o << "air_faces = " << face_list(s.drainage.air_faces) << "\n";
  o << "water_faces = " << face_list(s.drainage.water_faces) << "\n";
  o << "lateral = \"" << lateral_name(s.lateral) << "\"\n";
  o << "strain = \"" << strain_name(s.strain) << "\"\n";
  o << "surface_grid = " << s.surface_grid << "\n";
  o << "surface_fraction = " << fmt(s.surface_fraction) << "\n";
  o << "boundary_pores_in_saturation = " << (s.drainage.boundary_pores_in_saturation ? "true" : "false") << "\n";
  o << "trapping = " << (s.drainage.trapping ? "true" : "false") << "\n";
  o << "textural_pores = " << (s.textural.enabled ? "true" : "false") << "\n";
  o << "textural_coarse_diameter = " << fmt(s.textural.coarse_diameter_m) << "\n";
  o << "textural_fine_diameter = " << fmt(s.textural.fine_diameter_m) << "\n";
  o << "textural_coating_diameter = " << fmt(s.textural.coating_diameter_m) << "\n";
  o << "equilibrium_tolerance = " << fmt(s.equilibrium_tolerance) << "\n";
  o << "equilibrium_check_interval = " << s.equilibrium_check_interval << "\n";
  o << "equilibrium_max_steps = " << s.equilibrium_max_steps << "\n";
  o << "equilibrium_min_steps = " << s.equilibrium_min_steps << "\n";
  o << "equilibrium_max_force_ratio = " << fmt(s.equilibrium_max_force_ratio) << "\n";
  o << "fluid_update_displacement = " << fmt(s.fluid_update_displacement) << "\n";
  o << "fluid_retriangulate_displacement = " << fmt(s.fluid_retriangulate_displacement) << "\n";
  o << "fluid_geometry_tolerance = " << fmt(s.fluid_geometry_tolerance) << "\n";
  o << "fluid_retriangulate_rattler_displacement = " << fmt(s.fluid_retriangulate_rattler_displacement) << "\n";
  o << "rigid = " << (s.rigid ? "true" : "false") << "\n";
  o << "settle = " << (s.settle ? "true" : "false") << "\n";
  o << "retriangulate = " << (s.retriangulate ? "true" : "false") << "\n";
  o << "bridges = " << (s.bridges ? "true" : "false") << "\n";
  o << "bridge_law = \"" << (s.bridge_law == BridgeLaw::toroidal ? "toroidal" : "laplace_young") << "\"\n";
  o << "wall_throat_radius = \"" << wall_throat_radius_name(s.wall_throat_radius) << "\"\n";
  o << "laser_points = " << s.laser_points << "\n";
  o << "laser_lines = " << s.laser_lines << "\n";
  o << "permeability = " << (s.permeability ? "true" : "false") << "\n";
  o << "tortuosity = " << (s.tortuosity ? "true" : "false") << "\n";
  o << "section = " << (s.section ? "true" : "false") << "\n";
  o << "section_pixel = " << fmt(s.section_pixel_m) << "\n";
  o << "frames = [";
  for (std::size_t k = 0; k < s.frames.size(); ++k) o << (k ? ", " : "") << s.frames[k];
  o << "]\n";
  o << "frame_every = " << s.frame_every << "\n\n";
  o << "[dem]\n";
  o << "local_damping = " << fmt(s.dem.local_damping) << "\n";
  o << "dt_safety = " << fmt(s.dem.dt_safety) << "\n";
  o << "fixed_dt = " << fmt(s.dem.fixed_dt_s) << "\n";
  o << "density_scaling = " << fmt(s.dem.density_scaling) << "\n";
  o << "rebond = " << (s.dem.rebond ? "true" : "false") << "\n";
  o << "match_matrix_time_step = " << (s.dem.match_matrix_time_step ? "true" : "false") << "\n";
  o << "unloading_stiffness_ratio = " << fmt(s.dem.unloading_stiffness_ratio) << "\n";
  o << "threads = " << s.dem.n_threads << "\n";
  o << "verlet_skin_ratio = " << fmt(s.dem.verlet_skin_ratio) << "\n";
  o << "gravity = [" << fmt(s.dem.gravity_m_s2.x()) << ", " << fmt(s.dem.gravity_m_s2.y()) << ", "
    << fmt(s.dem.gravity_m_s2.z()) << "]\n";
  for (std::size_t k = 0; k < 2 && k < s.materials.size(); ++k) {
    const MaterialParams& p = s.materials[k];
    o << "\n[materials." << kMaterialNames[k] << "]\n";
    o << "young = " << fmt(p.young_Pa) << "\n";
    o << "bond_strength = " << fmt(p.bond_strength_Pa) << "\n";
    if (p.cohesion_Pa) o << "cohesion = " << fmt(*p.cohesion_Pa) << "\n";
    o << "stiffness_ratio = " << fmt(p.stiffness_ratio) << "\n";
    o << "friction_deg = " << fmt(p.friction_deg) << "\n";
    if (p.residual_friction_deg) o << "residual_friction_deg = " << fmt(*p.residual_friction_deg) << "\n";
    o << "density = " << fmt(p.density_kg_m3) << "\n";
    o << "weibull_shape = " << fmt(p.weibull_shape) << "\n";
    o << "cohesive = " << (p.cohesive ? "true" : "false") << "\n";
  }
  return o.str();
}

}  // namespace drilos::core
