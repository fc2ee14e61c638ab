// Stage 6 of a pressure step: the outputs of the finished steps and the checkpoint, each
// written to a temporary and renamed (docs/formats.md § run files): run.h5, curve.csv,
// checkpoint.h5 and the optional ParaView frames. read_checkpoint() restores a context from
// the checkpoint for a resumed run, which then gives the same result as an uninterrupted one.
#include <algorithm>
#include <cstdio>
#include <sstream>
#include <utility>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/base/toml_config.hpp"
#include "run_context.hpp"

namespace drilos::core::run {
namespace {

bool wants_frame(const SimulationSettings& s, std::int64_t step) {
  if (s.frame_every > 0 && step % s.frame_every == 0) return true;
  return std::find(s.frames.begin(), s.frames.end(), step) != s.frames.end();
}

// ParaView frames of the particles (displacement, fluid force, broken bonds) and pores.
void write_frames(const Context& c, std::int64_t step) {
  const std::size_t n = c.packing.size();
  std::vector<Vec3> disp(n);
  for (std::size_t i = 0; i < n; ++i) disp[i] = c.positions()[i] - c.packing.position[i];
  std::vector<std::int32_t> broken(n, 0);
  if (!c.s.rigid)
    for (std::size_t b = 0; b < c.model.n_bonds(); ++b)
      if (c.state.bond_broken[b]) {
        ++broken[static_cast<std::size_t>(c.model.bond_i[b])];
        ++broken[static_cast<std::size_t>(c.model.bond_j[b])];
      }
  char name[64];
  std::snprintf(name, sizeof name, "%04lld.vtp", static_cast<long long>(step));
  const auto dir = c.options.out_dir / "frames";
  std::filesystem::create_directories(dir);
  const observe::Particles parts{c.positions(), c.packing.radius, c.packing.aggregate, c.packing.material, {}};
  observe::write_frames((dir / ("particles_" + std::string(name))).string(),
                        (dir / ("pores_" + std::string(name))).string(), parts, disp, c.fluid, broken,
                        observe::pores_of(c.net, c.ds.phase));
}

std::vector<double> flat(const std::vector<Vec3>& v) {
  std::vector<double> out(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int a = 0; a < 3; ++a) out[3 * i + static_cast<std::size_t>(a)] = v[i][a];
  return out;
}

// The first line where two settings texts differ, with its section: "[dem] local_damping = 0.2"
// against the other's line ("(absent)" past its end).
std::pair<std::string, std::string> first_difference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb, section;
  for (;;) {
    const bool ga = static_cast<bool>(std::getline(sa, la)), gb = static_cast<bool>(std::getline(sb, lb));
    if (!ga && !gb) return {};
    if (!ga) la = "(absent)";
    if (!gb) lb = "(absent)";
    if (la != lb) return {section + la, section + lb};
    if (!la.empty() && la.front() == '[') section = la + " ";
  }
}

// The checkpoint's settings as this binary reads them: a checkpoint written before a key was
// added lacks that key, which then takes its default, as in a run asked for now. Empty when
// the text does not read (a key this binary does not know: a newer binary's checkpoint).
std::string settings_as_read(const std::string& text, const std::string& where) {
  try {
    ConfigFile doc = ConfigFile::parse(text, where);
    SimulationSettings s;
    read_simulation_settings(doc, s);
    doc.finish();
    return settings_toml(s);
  } catch (const Error&) {
    return {};
  }
}

// Refuses a checkpoint made with other settings, naming the first key that differs.
void check_settings(const Context& c, const std::string& stored, const std::string& where) {
  if (stored == c.settings_text) return;
  const std::string as_read = settings_as_read(stored, where + " settings_toml");
  if (as_read == c.settings_text) return;
  const auto [theirs, ours] = first_difference(as_read.empty() ? stored : as_read, c.settings_text);
  fail(where, "settings_toml", "'" + theirs + "' (settings of another run)", "'" + ours + "', as this run asks");
}

}  // namespace

void write_checkpoint(const Context& c) {
  AtomicFile out(c.checkpoint_path);
  {
    auto f = h5::File::create(out.temp_path());
    f.set_attr("/", "next_step", static_cast<std::int64_t>(c.records.size()));
    f.set_attr("/", "packing_hash", c.options.packing_hash);
    f.set_attr("/", "settings_toml", c.settings_text);
    f.set_attr("/", "rigid", static_cast<std::int64_t>(c.s.rigid ? 1 : 0));
    if (!c.s.rigid) save_state(c.state, f, "dem_state");
    f.write<double>("positions", flat(c.positions()).data(), {c.packing.size(), 3}, "m");
    f.write<std::uint8_t>("drainage/phase", c.ds.phase, "1");
    f.write<std::uint8_t>("drainage/trapped", c.ds.trapped, "1");
    f.write<double>("drainage/trap_pc", c.ds.trap_pc, "Pa");
    f.write<std::uint8_t>("drainage/in_reservoir", c.ds.in_reservoir, "1");
    f.write<double>("drainage/pc", std::vector<double>{c.ds.pc}, "Pa");
    runfile::write_steps(f, "steps", c.records);
    f.write<double>("run/initial_height", std::vector<double>{c.h0, c.h0_surface, c.h0_laser}, "m");
    f.write<std::int64_t>("run/settle", std::vector<std::int64_t>{c.meta.settle_steps, c.meta.settle_converged ? 1 : 0}, "1");
    f.write<std::int64_t>("run/settle_cracks",
                          std::vector<std::int64_t>(c.meta.settle_cracks.begin(), c.meta.settle_cracks.end()), "1");
    f.write<double>("run/settle_crack_area", std::vector<double>{c.meta.settle_crack_area}, "m2");
    f.write<std::int64_t>("run/throat_class_count", std::vector<std::int64_t>(c.classes.begin(), c.classes.end()), "1");
    f.write<std::uint8_t>("run/interface_grains", c.layers.interface, "1");
    f.write<double>("run/layer_initial_height", std::vector<double>(c.layers.h0.begin(), c.layers.h0.end()), "m");
  }
  out.commit();
}

void read_checkpoint(Context& c) {
  const auto f = h5::File::open(c.checkpoint_path);
  const std::string where = c.checkpoint_path.string();
  if (f.attr_string("/", "packing_hash") != c.options.packing_hash)
    fail(where, "packing_hash", f.attr_string("/", "packing_hash"), c.options.packing_hash + " (the packing of this run)");
  check_settings(c, f.attr_string("/", "settings_toml"), where);
  if (!c.s.rigid) c.state = load_state(c.model, f, "dem_state");
  const auto pos = f.read<double>("positions");
  if (pos.size() != 3 * c.packing.size())
    fail(where, "positions", std::to_string(pos.size() / 3) + " particles", std::to_string(c.packing.size()));
  for (std::size_t i = 0; i < c.packing.size(); ++i)
    c.rigid_position[i] = Vec3(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
  c.ds.phase = f.read<std::uint8_t>("drainage/phase");
  c.ds.trapped = f.read<std::uint8_t>("drainage/trapped");
  c.ds.trap_pc = f.read<double>("drainage/trap_pc");
  c.ds.in_reservoir = f.read<std::uint8_t>("drainage/in_reservoir");
  c.ds.pc = f.read<double>("drainage/pc").at(0);
  c.records = runfile::read_steps(f, "steps");
  const auto h = f.read<double>("run/initial_height");
  if (h.size() != 3) fail(where, "run/initial_height", std::to_string(h.size()) + " values", "3 (h0, surface, laser)");
  c.h0 = h[0];
  c.h0_surface = h[1];
  c.h0_laser = h[2];
  const auto st = f.read<std::int64_t>("run/settle");
  c.meta.settle_steps = st.at(0);
  c.meta.settle_converged = st.at(1) != 0;
  const auto sc = f.read<std::int64_t>("run/settle_cracks");
  for (std::size_t k = 0; k < 4; ++k) c.meta.settle_cracks[k] = sc.at(k);
  c.meta.settle_crack_area = f.read<double>("run/settle_crack_area").at(0);
  const auto cc = f.read<std::int64_t>("run/throat_class_count");
  for (std::size_t k = 0; k < 4; ++k) c.classes[k] = cc.at(k);
  c.layers.interface = f.read<std::uint8_t>("run/interface_grains");
  c.layers.present = !c.layers.interface.empty();
  const auto lh = f.read<double>("run/layer_initial_height");
  for (std::size_t k = 0; k < 3 && k < lh.size(); ++k) c.layers.h0[k] = lh[k];
}

void checkpoint_stage(Context& c, std::int64_t step) {
  if (!c.files) return;
  c.meta.completed = static_cast<std::int64_t>(c.records.size()) == c.n_steps;
  if (wants_frame(c.s, step)) write_frames(c, step);
  runfile::write_run_h5(c.options.out_dir / "run.h5", c.records, c.meta);
  write_text_atomic(c.options.out_dir / "curve.csv", runfile::curve_csv(c.records));
  write_checkpoint(c);
}

}  // namespace drilos::core::run
