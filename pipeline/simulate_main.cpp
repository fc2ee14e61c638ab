// drilos-simulate: packing + micro parameters + options → run.h5, curve.csv (and a
// checkpoint for --resume). Settings come, in this order, from the defaults, --config (a
// TOML with [drainage], [dem], [materials.*]), --micro (a TOML with [materials.*], e.g.
// written by drilos-calibrate), then the command-line flags.
#include <cstdio>
#include <omp.h>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "drilos/base/error.hpp"
#include "drilos/base/folder_lock.hpp"
#include "drilos/base/toml_config.hpp"
#include "drilos/base/atomic_file.hpp"
#include "drilos/calib/two_segment.hpp"
#include "drilos/core/drainage_run.hpp"
#include "drilos/core/observables.hpp"
#include "drilos/core/packing.hpp"
#include "drilos/core/packing_input.hpp"
#include "drilos/core/version.hpp"
#include "drilos/base/main.hpp"
#include "drilos/pipeline/stages.hpp"
#include "drilos/pipeline/sweep.hpp"

namespace {

std::vector<double> parse_list(const std::string& text, const std::string& flag) {
  std::vector<double> v;
  std::string s = text;
  for (char& c : s)
    if (c == ',' || c == ';') c = ' ';
  std::istringstream in(s);
  std::string tok;
  while (in >> tok) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0')
      drilos::fail("command line", flag, "'" + tok + "'", "a comma-separated list of numbers");
    v.push_back(x);
  }
  return v;
}

int run(int argc, char** argv) {
  using namespace drilos;
  using namespace drilos::core;
  CLI::App app{"drilos-simulate: coupled DEM-2PFV drainage of a packing (or --rigid invasion only)"};
  std::string packing_path, box_text, config_path, micro_path, out_dir = "run", pc_list;
  std::optional<double> young, bond, coat_young, coat_bond, gamma, unloading_ratio, pc_first, pc_last, pc_step,
      tolerance, max_force_ratio, fluid_update, fluid_retriangulate, fluid_retriangulate_rattler;
  std::optional<std::int64_t> max_steps, min_steps, check_interval, threads, frame_every, laser_lines;
  std::optional<std::string> air_face, water_face, bridge_law, frames, lateral, strain, wall_throat;
  bool textural = false;
  bool rigid = false, resume = false, no_bridges = false, no_trapping = false, no_retri = false, no_perm = false,
       no_tort = false, no_section = false, quiet = false;
  app.add_option("packing", packing_path, "packing.h5 or text packing 'x y z r [material [aggregate]]' [m]")
      ->required();
  app.add_option("--box", box_text, "box of a text packing: x0,y0,z0,x1,y1,z1 [m] (default: bounding box)");
  app.add_option("--preset,--config", config_path,
                 "a preset (name or file), or a TOML with [drainage], [dem], [materials.matrix|coating] "
                 "(--preset as in drilos run and drilos-pack; --config is the same option)");
  app.add_option("--micro", micro_path, "TOML with [materials.matrix|coating] young, bond_strength");
  app.add_option("--young", young, "matrix particle stiffness E [Pa]");
  app.add_option("--bond-strength", bond, "matrix bond strength σt [Pa]");
  app.add_option("--coating-young", coat_young, "coating particle stiffness E [Pa]");
  app.add_option("--coating-bond-strength", coat_bond, "coating bond strength σt [Pa]");
  app.add_option("--gamma", gamma, "surface tension γ [N/m] (0.0728)");
  app.add_option("--unloading-stiffness-ratio", unloading_ratio,
                 "λ ≥ 1: unbonded contacts unload with λ kn, keeping 1 − 1/λ of their overlap "
                 "(Walton–Braun; 1 = elastic JCFpm; preset key [dem] unloading_stiffness_ratio)");
  app.add_option("--pc-first", pc_first, "first capillary pressure [Pa] (50)");
  app.add_option("--pc-last", pc_last, "last capillary pressure [Pa] (10000)");
  app.add_option("--pc-step", pc_step, "capillary pressure step [Pa] (50)");
  app.add_option("--pc-list", pc_list, "explicit capillary pressures [Pa], comma-separated, increasing");
  app.add_option("--air-faces,--air-face", air_face,
                 "air reservoir faces, comma-separated: xmin,xmax,ymin,ymax,zmin,zmax (zmax)");
  app.add_option("--water-faces,--water-face", water_face, "water reservoir faces, comma-separated (zmin)");
  app.add_option("--lateral", lateral, "side boundaries: fixed (rigid walls) or membrane (unconfined) (fixed)");
  app.add_option("--strain", strain, "strain observable: surface (whole top face) or laser (surface)");
  app.add_option("--wall-throat-radius", wall_throat,
                 "entry radius of throats on a box face: ms_p (exact for a flat wall) or inscribed (YADE) (ms_p)");
  app.add_option("--tolerance", tolerance, "unbalanced-force ratio of equilibrium (0.01)");
  app.add_option("--max-steps", max_steps, "DEM step cap per pressure step (100000)");
  app.add_option("--min-steps", min_steps, "DEM steps always taken per pressure step (0)");
  app.add_option("--check-interval", check_interval, "DEM steps between equilibrium checks (100)");
  app.add_option("--max-force-ratio", max_force_ratio,
                 "largest particle resultant / mean contact force of equilibrium (1; inf: no bound)");
  app.add_option("--fluid-update", fluid_update,
                 "rebuild the network and fluid forces when a grain has moved this fraction of its radius (0.1; 0: forces constant)");
  app.add_option("--fluid-retriangulate", fluid_retriangulate,
                 "between such updates keep the network's cells (geometry moved with the grains) until a grain has moved "
                 "this fraction of its radius (0.5; 0: triangulate afresh at every update)");
  app.add_option("--fluid-retriangulate-rattler", fluid_retriangulate_rattler,
                 "the same bound for a rattler, a grain with no bond and fewer than four contacts (2.0; "
                 "at most --fluid-retriangulate: no exception)");
  app.add_option("--laser-lines", laser_lines, "parallel laser lines averaged for the height (1)");
  app.add_option("--threads", threads, "OpenMP threads of the run: DEM, pore network, observables (0: all)");
  app.add_option("--bridge-law", bridge_law, "laplace_young (default) or toroidal");
  app.add_option("--frames", frames, "pressure-step indices of ParaView frames, comma-separated");
  app.add_option("--frame-every", frame_every, "a ParaView frame every n pressure steps");
  app.add_option("--out", out_dir, "output folder (run.h5, curve.csv, checkpoint.h5, frames/)");
  app.add_flag("--rigid", rigid, "particles fixed: pure invasion pc-Sw curve");
  app.add_flag("--resume", resume, "continue an interrupted run from <out>/checkpoint.h5");
  app.add_flag("--no-bridges", no_bridges, "no pendular bridges");
  app.add_flag("--no-trapping", no_trapping, "both phases stay connected to their reservoirs (water through films): nothing is trapped");
  CLI::Option* textural_flag = app.add_flag("--textural-pores,!--no-textural-pores", textural,
               "pores inside one aggregate (or the coating) take the invasion radii of the real primaries "
               "(docs/physics.md § 4; preset key [drainage] textural_pores)");
  app.add_flag("--no-retriangulate", no_retri, "keep the initial pore network (YADE-like)");
  app.add_flag("--no-permeability", no_perm, "skip the permeability observable");
  app.add_flag("--no-tortuosity", no_tort, "skip the tortuosity observable");
  app.add_flag("--no-section", no_section, "skip the section-area observable");
  app.add_flag("--quiet", quiet, "no progress lines");
  app.set_version_flag("--version", version_string());
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }

  // Settings: defaults ← --config ← --micro ← flags. A config may be a whole preset: the
  // sections of the other stages are read (and so checked) by their owners, then ignored.
  SimulationSettings s;
  // The pressure range of the files, key by key, so that a flag replaces one key only
  struct PcRange {
    std::optional<double> first, last, step;
    bool list = false;       // an explicit pc_steps list was given
    std::string list_source;
  } range;
  auto read_settings_file = [&](const std::string& path, bool whole_preset) {
    ConfigFile doc = ConfigFile::load(path);
    read_simulation_settings(doc, s);
    if (whole_preset) {
      (void)read_packing_settings(doc.table("packing"));
      (void)pipeline::read_sweep_settings(doc.table("sweep"));
      (void)pipeline::read_train_settings(doc.table("train"));
      (void)pipeline::read_calibrate_settings(doc.table("calibrate"));
      (void)pipeline::read_pipeline_settings(doc.table("pipeline"));
    }
    doc.finish();
    pipeline::validate_settings_of(s, path);
    ConfigFile again = ConfigFile::load(path);
    const ConfigTable d = again.table("drainage");
    if (d.has("pc_steps")) range = PcRange{.first = {}, .last = {}, .step = {}, .list = true, .list_source = path};
    if (d.has("pc_first")) range.first = d.get("pc_first", 0.0), range.list = false;
    if (d.has("pc_last")) range.last = d.get("pc_last", 0.0), range.list = false;
    if (d.has("pc_step")) range.step = d.get("pc_step", 0.0), range.list = false;
  };
  if (!config_path.empty()) read_settings_file(resolve_preset(config_path).string(), true);
  if (!micro_path.empty()) read_settings_file(micro_path, false);
  if (young) s.materials[kMatrix].young_Pa = *young;
  if (bond) s.materials[kMatrix].bond_strength_Pa = *bond;
  if (coat_young) s.materials[kCoating].young_Pa = *coat_young;
  if (coat_bond) s.materials[kCoating].bond_strength_Pa = *coat_bond;
  if (gamma) s.drainage.surface_tension = *gamma;
  if (unloading_ratio) s.dem.unloading_stiffness_ratio = *unloading_ratio;  // (checked by validate_settings_of)
  if (!pc_list.empty()) {
    if (pc_first || pc_last || pc_step)
      fail("command line", "--pc-list", "with --pc-first/--pc-last/--pc-step", "one or the other");
    s.drainage.pc_steps = parse_list(pc_list, "--pc-list");
  } else if (pc_first || pc_last || pc_step) {
    if (range.list)
      fail("command line", pc_first ? "--pc-first" : pc_last ? "--pc-last" : "--pc-step",
           "a range flag with [drainage] pc_steps, an explicit list, in " + range.list_source,
           "--pc-list to replace the list, or pc_first/pc_last/pc_step in the file");
    // Each flag replaces its own key; the others keep the file's value (else the default)
    const double first = pc_first.value_or(range.first.value_or(50.0));
    const double last = pc_last.value_or(range.last.value_or(10000.0));
    const double step = pc_step.value_or(range.step.value_or(50.0));
    if (!(step > 0.0)) fail("command line", "--pc-step", std::to_string(step), "a step > 0 Pa");
    if (!(first > 0.0)) fail("command line", "--pc-first", std::to_string(first), "a pressure > 0 Pa");
    if (last < first)
      fail("command line", pc_last ? "--pc-last" : "--pc-first",
           "pc_last " + std::to_string(last) + " below pc_first " + std::to_string(first), "pc_last ≥ pc_first");
    s.drainage.pc_steps = DrainageSettings::default_pc_steps(first, last, step);
  }
  if (air_face) s.drainage.air_faces = face_mask_from_names(*air_face, "--air-faces");
  if (water_face) s.drainage.water_faces = face_mask_from_names(*water_face, "--water-faces");
  if (lateral) {
    if (*lateral == "fixed") s.lateral = LateralBoundary::kFixed;
    else if (*lateral == "membrane") s.lateral = LateralBoundary::kMembrane;
    else fail("command line", "--lateral", "'" + *lateral + "'", "fixed or membrane");
  }
  if (wall_throat) {
    if (*wall_throat == "ms_p") s.wall_throat_radius = WallThroatRadius::ms_p;
    else if (*wall_throat == "inscribed") s.wall_throat_radius = WallThroatRadius::inscribed;
    else fail("command line", "--wall-throat-radius", "'" + *wall_throat + "'", "ms_p or inscribed");
  }
  if (strain) {
    if (*strain == "surface") s.strain = StrainObservable::kSurface;
    else if (*strain == "laser") s.strain = StrainObservable::kLaser;
    else fail("command line", "--strain", "'" + *strain + "'", "surface or laser");
  }
  if (tolerance) s.equilibrium_tolerance = *tolerance;
  if (max_force_ratio) s.equilibrium_max_force_ratio = *max_force_ratio;
  if (fluid_update) s.fluid_update_displacement = *fluid_update;
  if (fluid_retriangulate) s.fluid_retriangulate_displacement = *fluid_retriangulate;
  if (fluid_retriangulate_rattler) s.fluid_retriangulate_rattler_displacement = *fluid_retriangulate_rattler;
  if (laser_lines) s.laser_lines = static_cast<int>(*laser_lines);
  if (max_steps) s.equilibrium_max_steps = *max_steps;
  if (min_steps) s.equilibrium_min_steps = *min_steps;
  if (check_interval) s.equilibrium_check_interval = *check_interval;
  if (threads) s.dem.n_threads = static_cast<int>(*threads);
  if (bridge_law) {
    if (*bridge_law == "laplace_young") s.bridge_law = BridgeLaw::laplace_young;
    else if (*bridge_law == "toroidal") s.bridge_law = BridgeLaw::toroidal;
    else fail("command line", "--bridge-law", "'" + *bridge_law + "'", "laplace_young or toroidal");
  }
  if (frames) {
    s.frames.clear();
    for (const double f : parse_list(*frames, "--frames")) {
      if (f < 0) fail("command line", "--frames", std::to_string(f), "step indices ≥ 0");
      s.frames.push_back(static_cast<std::int64_t>(f));
    }
  }
  if (frame_every) s.frame_every = *frame_every;
  if (rigid) s.rigid = true;
  if (no_bridges) s.bridges = false;
  if (no_trapping) s.drainage.trapping = false;
  if (textural_flag->count() > 0) s.textural.enabled = textural;
  if (no_retri) s.retriangulate = false;
  if (no_perm) s.permeability = false;
  if (no_tort) s.tortuosity = false;
  if (no_section) s.section = false;
  pipeline::validate_settings_of(s, "command line");

  // Packing
  std::optional<std::pair<Vec3, Vec3>> box;
  if (!box_text.empty()) {
    const auto b = parse_list(box_text, "--box");
    if (b.size() != 6) fail("command line", "--box", std::to_string(b.size()) + " numbers", "6: x0,y0,z0,x1,y1,z1");
    box = std::make_pair(Vec3(b[0], b[1], b[2]), Vec3(b[3], b[4], b[5]));
  }
  const Packing packing = load_packing(packing_path, box);
  pipeline::check_observables(packing, s, packing_path);
  const FolderLock lock(out_dir);  // one process per output folder

  RunOptions o;
  o.out_dir = out_dir;
  o.resume = resume;
  o.packing_source = packing_path;
  o.packing_hash = file_hash(packing_path);
  o.quiet = quiet;
  // The fit of an earlier run in this folder is no longer valid once this one starts
  if (!out_dir.empty()) std::filesystem::remove(std::filesystem::path(out_dir) / "macro.toml");
  // The thread count bounds every OpenMP region of the run (DEM, pore network, observables):
  // with one DEM thread the network's regions otherwise ran on all cores, and their spin
  // waits took a quarter of the CPU of a one-thread soft run (perf, 2026-12-18)
  if (s.dem.n_threads > 0) omp_set_num_threads(s.dem.n_threads);
  const RunResult r = run_drainage(packing, s, o);
  if (!quiet && !r.steps.empty()) {
    const StepRecord& last = r.steps.back();
    std::fprintf(stderr, "done: %zu steps, final Sw %.4f, strain %.4e -> %s/run.h5, %s/curve.csv\n",
                 r.steps.size(), last.saturation, last.strain, out_dir.c_str(), out_dir.c_str());
  }
  // Macro parameters of the finished curve (seed §2.6): the two-segment fit, also in macro.toml
  if (r.completed && r.steps.size() >= 6) {
    std::vector<double> curve_pc, curve_strain;
    for (const StepRecord& st : r.steps) {
      curve_pc.push_back(st.pc);
      curve_strain.push_back(st.strain);
    }
    drilos::calib::TwoSegmentSettings fs;
    fs.min_points_per_segment = 3;
    fs.source = out_dir + "/curve.csv";
    const auto fit = drilos::calib::fit_two_segment(curve_pc, curve_strain, fs);
    std::int64_t cracks = 0;
    for (auto n : r.steps.back().cracks_cum) cracks += n;
    char text[512];
    std::snprintf(text, sizeof text,
                  "# two-segment fit of curve.csv (strain = a pc below x_star, b pc + c above)\n"
                  "a = %.6g        # [1/Pa]\nb = %.6g        # [1/Pa]\nc = %.6g        # [-]\n"
                  "x_star = %.6g   # [Pa]\nr2 = %.6g\nfinal_saturation = %.6g\ncracks = %lld\n",
                  fit.a, fit.b, fit.c, fit.x_star, fit.r2, r.steps.back().saturation,
                  static_cast<long long>(cracks));
    if (!out_dir.empty()) drilos::write_text_atomic(std::filesystem::path(out_dir) / "macro.toml", text);
    if (!quiet)
      std::fprintf(stderr, "fit: a %.4g 1/Pa, b %.4g 1/Pa, c %.4g, x* %.4g Pa (R² %.4f); cracks %lld\n", fit.a,
                   fit.b, fit.c, fit.x_star, fit.r2, static_cast<long long>(cracks));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return drilos::run_guarded([&] { return run(argc, argv); });
}
