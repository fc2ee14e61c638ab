// TOML and JSON writers of a calibration (layout in calibration_io.hpp). Both are built
// from one tree of keys and values so the two files cannot drift apart.
#include "drilos/calib/calibration_io.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <variant>
#include <vector>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"
#include "drilos/version.hpp"

namespace drilos::calib {
namespace {

// A small document tree: a table holds ordered (key, value) pairs.
struct Value;
using Table = std::vector<std::pair<std::string, Value>>;
struct Value {
  std::variant<double, long long, bool, std::string, std::vector<double>, std::vector<std::string>, Table> v;
};

Value num(double d) { return {d}; }
Value integer(long long i) { return {i}; }
Value boolean(bool b) { return {b}; }
Value text(std::string s) { return {std::move(s)}; }
Value nums(std::vector<double> d) { return {std::move(d)}; }
Value texts(std::vector<std::string> s) { return {std::move(s)}; }
Value table(Table t) { return {std::move(t)}; }

// A TOML key: bare when it only holds A-Za-z0-9_-, else quoted.
std::string escape(const std::string& s);
std::string toml_key(const std::string& k) {
  bool bare = !k.empty();
  for (char ch : k)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-')) bare = false;
  if (bare) return k;
  std::string q = "\"";
  q.append(escape(k));
  q.push_back('"');
  return q;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (ch == '\n') {
      out += "\\n";
      continue;
    }
    out += ch;
  }
  return out;
}

std::string format_double(double d, bool json) {
  if (std::isnan(d)) return json ? "null" : "nan";
  if (std::isinf(d)) return json ? "null" : (d > 0 ? "inf" : "-inf");
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, d);  // shortest exact round trip
  std::string s(buf, res.ptr);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";  // a float, not an integer
  return s;
}

std::string scalar(const Value& v, bool json) {
  std::ostringstream o;
  if (auto* d = std::get_if<double>(&v.v)) o << format_double(*d, json);
  else if (auto* i = std::get_if<long long>(&v.v)) o << *i;
  else if (auto* b = std::get_if<bool>(&v.v)) o << (*b ? "true" : "false");
  else if (auto* s = std::get_if<std::string>(&v.v)) o << '"' << escape(*s) << '"';
  else if (auto* dv = std::get_if<std::vector<double>>(&v.v)) {
    o << '[';
    for (std::size_t k = 0; k < dv->size(); ++k) o << (k ? ", " : "") << format_double((*dv)[k], json);
    o << ']';
  } else if (auto* sv = std::get_if<std::vector<std::string>>(&v.v)) {
    o << '[';
    for (std::size_t k = 0; k < sv->size(); ++k) o << (k ? ", " : "") << '"' << escape((*sv)[k]) << '"';
    o << ']';
  }
  return o.str();
}

// TOML: scalars of a table first, then its sub-tables as [a."b"] sections.
void emit_toml(std::ostringstream& o, const Table& t, const std::string& path) {
  for (const auto& [k, v] : t)
    if (!std::holds_alternative<Table>(v.v)) o << toml_key(k) << " = " << scalar(v, false) << '\n';
  for (const auto& [k, v] : t)
    if (auto* sub = std::get_if<Table>(&v.v)) {
      std::string p = path;  // appended piecewise (GCC 12 -Wrestrict false positive on a + b + c)
      if (!p.empty()) p.push_back('.');
      p.append(toml_key(k));
      o << "\n[" << p << "]\n";
      emit_toml(o, *sub, p);
    }
}

void emit_json(std::ostringstream& o, const Table& t, int indent) {
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  o << "{\n";
  for (std::size_t k = 0; k < t.size(); ++k) {
    o << pad << '"' << escape(t[k].first) << "\": ";
    if (auto* sub = std::get_if<Table>(&t[k].second.v)) emit_json(o, *sub, indent + 2);
    else o << scalar(t[k].second, true);
    o << (k + 1 < t.size() ? ",\n" : "\n");
  }
  o << std::string(static_cast<std::size_t>(indent), ' ') << '}';
}

Table build(const CalibrationRecord& rec) {
  if (!rec.problem || !rec.result) fail("", "calibration output", "no problem or result", "both");
  const InversionProblem& p = *rec.problem;
  const CalibrationResult& r = *rec.result;
  Table doc;
  // The answer, as drilos-simulate reads it
  Table cal;
  for (int i = 0; i < p.n_free(); ++i) cal.push_back({p.bounds[static_cast<std::size_t>(i)].name, num(r.runs[0].x[static_cast<std::size_t>(i)])});
  doc.push_back({"calibrated", table(cal)});
  // Provenance
  doc.push_back({"provenance", table({{"program", text("drilos-calibrate")},
                                      {"version", text(kVersion)},
                                      {"forest", text(rec.forest)},
                                      {"empirical", text(rec.empirical)},
                                      {"source", text(rec.target.source)},
                                      {"treatment", text(rec.target.treatment)},
                                      {"objective", text("seed Eq. 8: mean relative absolute error over a, b, c")},
                                      {"global_algorithm", text(to_string(rec.settings.global))},
                                      {"local_algorithm", text(to_string(rec.settings.local))},
                                      {"global_max_evals", integer(rec.settings.global_max_evals)},
                                      {"local_max_evals", integer(rec.settings.local_max_evals)},
                                      {"n_restarts", integer(rec.settings.n_restarts)},
                                      {"n_polish", integer(rec.settings.n_polish)},
                                      {"seed", integer(static_cast<long long>(rec.settings.seed))},
                                      {"seconds", num(r.seconds)},
                                      {"cpu_seconds", num(r.cpu_seconds)}})});
  doc.push_back({"target", table({{"names", texts({"a", "b", "c"})},
                                  {"units", texts({"1/Pa", "1/Pa", "-"})},
                                  {"mean", nums({rec.target.a, rec.target.b, rec.target.c})},
                                  {"se", nums({rec.target.se_a, rec.target.se_b, rec.target.se_c})}})});
  // Per parameter: bounds and the three runs
  Table params;
  for (std::size_t i = 0; i < r.parameters.size(); ++i) {
    const auto& s = r.parameters[i];
    const auto& b = p.bounds[i];
    params.push_back({s.name, table({{"lower", num(b.lower)},
                                     {"upper", num(b.upper)},
                                     {"log_scale", boolean(b.log_scale)},
                                     {"runs", nums({s.values[0], s.values[1], s.values[2]})},
                                     {"mean", num(s.mean)},
                                     {"cv", num(s.cv)}})});
  }
  doc.push_back({"parameters", table(params)});
  // The three runs
  Table runs;
  const char* run_names[3] = {"mean", "plus_se", "minus_se"};
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& ir = r.runs[k];
    std::vector<std::string> stages;
    for (const auto& st : ir.stages) {
      char buf[64];
      std::snprintf(buf, sizeof buf, " (%d evaluations, best OF %.4g)", st.n_evals, st.objective);
      stages.push_back(st.stage + ": " + st.stop_reason + buf);
    }
    runs.push_back({run_names[k], table({{"target", nums({ir.target[0], ir.target[1], ir.target[2]})},
                                         {"predicted", nums({ir.predicted[0], ir.predicted[1], ir.predicted[2]})},
                                         {"parameters", nums(ir.x)},
                                         {"objective", num(ir.objective)},
                                         {"n_evaluations", integer(ir.n_evals)},
                                         {"seconds", num(ir.seconds)},
                                         {"stages", texts(stages)},
                                         {"warnings", texts(ir.warnings)}})});
  }
  doc.push_back({"runs", table(runs)});
  // Identifiability check
  if (rec.identifiability) {
    const auto& id = *rec.identifiability;
    Table t{{"objective", num(id.inversion.objective)}};
    for (const auto& pr : id.profiles)
      t.push_back({pr.name, table({{"truth", num(pr.truth)},
                                   {"recovered", num(pr.recovered)},
                                   {"relative_error", num(pr.relative_error)},
                                   {"unit_error", num(pr.unit_error)},
                                   {"max_increase", num(pr.max_increase)},
                                   {"flat_fraction", num(pr.flat_fraction)},
                                   {"flat", boolean(pr.flat)},
                                   {"profile_values", nums(pr.grid)},
                                   {"profile_objective", nums(pr.objective)}})});
    doc.push_back({"identifiability", table(t)});
  }
  return doc;
}

}  // namespace

std::string calibration_toml(const CalibrationRecord& rec) {
  std::ostringstream o;
  o << "# drilos-calibrate: micro parameters from the forest inversion (seed §2.6, Eq. 8)\n";
  const Table doc = build(rec);
  emit_toml(o, doc, "");
  return o.str();
}

std::string calibration_json(const CalibrationRecord& rec) {
  std::ostringstream o;
  emit_json(o, build(rec), 0);
  o << '\n';
  return o.str();
}

void write_calibration_toml(const std::filesystem::path& path, const CalibrationRecord& rec) {
  write_text_atomic(path, calibration_toml(rec));
}

void write_calibration_json(const std::filesystem::path& path, const CalibrationRecord& rec) {
  write_text_atomic(path, calibration_json(rec));
}

}  // namespace drilos::calib

namespace drilos::calib {

std::string micro_toml(const InversionProblem& problem, const CalibrationResult& result,
                       const std::vector<std::pair<std::string, std::string>>& map) {
  // Resolve "material.key" for each parameter
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, double>>>> materials;
  for (int i = 0; i < problem.n_free(); ++i) {
    const std::string& name = problem.bounds[static_cast<std::size_t>(i)].name;
    std::string target = name;
    for (const auto& [from, to] : map)
      if (from == name) target = to;
    if (target.rfind("materials.", 0) == 0) target = target.substr(10);
    const auto dot = target.find('.');
    const std::string key = dot == std::string::npos ? "" : target.substr(dot + 1);
    if (dot == std::string::npos || dot == 0 || (key != "young" && key != "bond_strength"))
      fail("--micro-out", "parameter '" + name + "'", "no mapping ('" + target + "')",
           "--micro-map " + name + "=<material>.young or <material>.bond_strength");
    const std::string material = target.substr(0, dot);
    auto it = std::find_if(materials.begin(), materials.end(), [&](const auto& m) { return m.first == material; });
    if (it == materials.end()) {
      materials.push_back({material, {}});
      it = materials.end() - 1;
    }
    for (const auto& kv : it->second)
      if (kv.first == key) fail("--micro-out", "parameter '" + name + "'", material + "." + key + " twice", "one parameter per key");
    it->second.push_back({key, result.runs[0].x[static_cast<std::size_t>(i)]});
  }
  std::ostringstream o;
  o << "# drilos-calibrate: calibrated micro parameters (run on the empirical mean), for\n"
       "# drilos-simulate --micro. Units: young [Pa], bond_strength [Pa].\n";
  for (const auto& [material, kvs] : materials) {
    o << "\n[materials." << material << "]\n";
    for (const auto& [key, value] : kvs) o << key << " = " << format_double(value, false) << '\n';
  }
  return o.str();
}

void write_micro_toml(const std::filesystem::path& path, const InversionProblem& problem,
                      const CalibrationResult& result,
                      const std::vector<std::pair<std::string, std::string>>& map) {
  write_text_atomic(path, micro_toml(problem, result, map));
}

}  // namespace drilos::calib
