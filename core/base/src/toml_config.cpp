#include "drilos/base/toml_config.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "drilos/base/error.hpp"

namespace drilos {

ConfigFile::~ConfigFile() = default;
ConfigFile::ConfigFile(ConfigFile&&) noexcept = default;
ConfigFile& ConfigFile::operator=(ConfigFile&&) noexcept = default;

ConfigFile ConfigFile::parse(const std::string& text, const std::string& source_name) {
  ConfigFile f;
  f.source_ = source_name;
  f.read_keys_ = std::make_shared<std::vector<std::string>>();
  try {
    f.table_ = std::make_unique<toml::table>(toml::parse(text, source_name));
  } catch (const toml::parse_error& e) {
    std::ostringstream where;
    where << "line " << e.source().begin.line << ", column " << e.source().begin.column;
    fail(source_name, where.str(), std::string(e.description()), "valid TOML");
  }
  return f;
}

ConfigFile ConfigFile::load(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) fail(path.string(), "", "cannot open the file", "a readable TOML file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path.string());
}

ConfigTable ConfigFile::root() {
  ConfigTable t;
  t.table_ = table_.get();
  t.source_ = &source_;
  t.read_keys_ = read_keys_;
  return t;
}

bool ConfigFile::has(const std::string& name) const { return table_->contains(name); }

ConfigTable ConfigFile::table(const std::string& name) { return root().sub(name); }

void ConfigFile::finish() const { finish_section(""); }

void ConfigFile::finish_section(const std::string& section) const {
  std::vector<std::string> unknown;
  // Walk every leaf and every table; a leaf never read (and not under a read table) is unknown.
  auto walk = [&](auto&& self, const toml::table& t, const std::string& prefix) -> void {
    for (const auto& [k, v] : t) {
      const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
      if (prefix.empty() && !section.empty() && key != section) continue;  // another section
      if (const auto* sub = v.as_table()) {
        self(self, *sub, key);
      } else if (std::find(read_keys_->begin(), read_keys_->end(), key) == read_keys_->end()) {
        unknown.push_back(key);
      }
    }
  };
  walk(walk, *table_, "");
  if (!unknown.empty()) {
    std::string list;
    for (const auto& u : unknown) list += (list.empty() ? "'" : ", '") + u + "'";
    fail(source_, "key " + list, "unknown key" + std::string(unknown.size() > 1 ? "s" : ""),
         "only documented keys (see data/presets/*.toml); check the spelling");
  }
}

void ConfigTable::mark(const std::string& key) const {
  read_keys_->push_back(prefix_.empty() ? key : prefix_ + "." + key);
}

bool ConfigTable::has(const std::string& key) const { return table_ && table_->contains(key); }

void ConfigTable::fail(const std::string& key, const std::string& found, const std::string& expected) const {
  drilos::fail(*source_, "key '" + (prefix_.empty() ? key : prefix_ + "." + key) + "'", found, expected);
}

ConfigTable ConfigTable::sub(const std::string& name) const {
  ConfigTable t;
  t.source_ = source_;
  t.read_keys_ = read_keys_;
  t.prefix_ = prefix_.empty() ? name : prefix_ + "." + name;
  if (table_) {
    if (const auto* node = table_->get(name)) {
      if (!node->is_table()) fail(name, "a value", "a table [" + t.prefix_ + "]");
      t.table_ = node->as_table();
    }
  }
  return t;
}

namespace {

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}

template <class T>
T convert(const ConfigTable& t, const std::string& key, const toml::node& n);

template <>
double convert<double>(const ConfigTable& t, const std::string& key, const toml::node& n) {
  if (auto v = n.value_exact<double>()) return *v;
  if (auto v = n.value_exact<int64_t>()) return static_cast<double>(*v);
  t.fail(key, type_name(n), "a number");
}
template <>
int64_t convert<int64_t>(const ConfigTable& t, const std::string& key, const toml::node& n) {
  if (auto v = n.value_exact<int64_t>()) return *v;
  t.fail(key, type_name(n), "an integer");
}
template <>
bool convert<bool>(const ConfigTable& t, const std::string& key, const toml::node& n) {
  if (auto v = n.value_exact<bool>()) return *v;
  t.fail(key, type_name(n), "true or false");
}
template <>
std::string convert<std::string>(const ConfigTable& t, const std::string& key, const toml::node& n) {
  if (auto v = n.value_exact<std::string>()) return *v;
  t.fail(key, type_name(n), "a string");
}
template <>
std::vector<double> convert<std::vector<double>>(const ConfigTable& t, const std::string& key,
                                                  const toml::node& n) {
  const auto* arr = n.as_array();
  if (!arr) t.fail(key, type_name(n), "an array of numbers");
  std::vector<double> out;
  for (const auto& e : *arr) out.push_back(convert<double>(t, key, e));
  return out;
}

template <>
std::vector<std::string> convert<std::vector<std::string>>(const ConfigTable& t, const std::string& key,
                                                            const toml::node& n) {
  const auto* arr = n.as_array();
  if (!arr) t.fail(key, type_name(n), "an array of strings");
  std::vector<std::string> out;
  for (const auto& e : *arr) out.push_back(convert<std::string>(t, key, e));
  return out;
}

}  // namespace

template <class T>
T ConfigTable::get(const std::string& key, const T& fallback) const {
  mark(key);
  if (!table_) return fallback;
  const toml::node* n = table_->get(key);
  if (!n) return fallback;
  return convert<T>(*this, key, *n);
}

template <class T>
T ConfigTable::require(const std::string& key) const {
  mark(key);
  const toml::node* n = table_ ? table_->get(key) : nullptr;
  if (!n) fail(key, "nothing", "a value (the key is required)");
  return convert<T>(*this, key, *n);
}

template double ConfigTable::get<double>(const std::string&, const double&) const;
template int64_t ConfigTable::get<int64_t>(const std::string&, const int64_t&) const;
template bool ConfigTable::get<bool>(const std::string&, const bool&) const;
template std::string ConfigTable::get<std::string>(const std::string&, const std::string&) const;
template std::vector<double> ConfigTable::get<std::vector<double>>(const std::string&,
                                                                   const std::vector<double>&) const;
template double ConfigTable::require<double>(const std::string&) const;
template int64_t ConfigTable::require<int64_t>(const std::string&) const;
template bool ConfigTable::require<bool>(const std::string&) const;
template std::string ConfigTable::require<std::string>(const std::string&) const;
template std::vector<double> ConfigTable::require<std::vector<double>>(const std::string&) const;
template std::vector<std::string> ConfigTable::get<std::vector<std::string>>(
    const std::string&, const std::vector<std::string>&) const;
template std::vector<std::string> ConfigTable::require<std::vector<std::string>>(const std::string&) const;

}  // namespace drilos
