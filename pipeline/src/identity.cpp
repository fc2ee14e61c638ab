// Stage identities (see identity.hpp).
#include "drilos/pipeline/identity.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/hash.hpp"

namespace drilos::pipeline {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// A value as shown in a message: long arrays (pressure steps) shortened
std::string shown(const std::string& v) {
  if (v.size() <= 48) return v;
  return v.substr(0, 40) + " … (" + std::to_string(v.size()) + " characters)";
}

}  // namespace

void Identity::add_toml(const std::string& toml_text, const std::string& prefix) {
  std::istringstream in(toml_text);
  std::string line, table = prefix;
  while (std::getline(in, line)) {
    // Comments: a '#' outside a string (the writers quote no '#')
    bool quoted = false;
    for (std::size_t k = 0; k < line.size(); ++k) {
      if (line[k] == '"') quoted = !quoted;
      if (line[k] == '#' && !quoted) {
        line.resize(k);
        break;
      }
    }
    line = trim(line);
    if (line.empty()) continue;
    if (line.front() == '[' && line.back() == ']') {
      const std::string name = trim(line.substr(1, line.size() - 2));
      table = prefix.empty() ? name : prefix + "." + name;
      continue;
    }
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = trim(line.substr(0, eq));
    entries_[table.empty() ? key : table + "." + key] = trim(line.substr(eq + 1));
  }
}

std::string Identity::text() const {
  std::string out = "# drilos stage identity: the settings and inputs this output was made from\n";
  for (const auto& [k, v] : entries_) out += k + " = " + v + "\n";
  return out;
}

std::string Identity::hash() const {
  const std::string t = text();
  Hasher h;
  h.bytes(t.data(), t.size());
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h.digest()));
  return buf;
}

Identity Identity::parse(const std::string& text) {
  Identity id;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto eq = line.find(" = ");
    if (eq == std::string::npos) continue;
    id.entries_[line.substr(0, eq)] = line.substr(eq + 3);
  }
  return id;
}

std::optional<Identity> Identity::load(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return parse(s.str());
}

void Identity::save(const std::filesystem::path& path) const { write_text_atomic(path, text()); }

std::string Identity::differences(const Identity& recorded, std::size_t max_items) const {
  std::vector<std::string> items;
  for (const auto& [k, v] : entries_) {
    const auto it = recorded.entries_.find(k);
    if (it == recorded.entries_.end()) items.push_back(k + ": (not recorded) → " + shown(v));
    else if (it->second != v) items.push_back(k + ": " + shown(it->second) + " → " + shown(v));
  }
  for (const auto& [k, v] : recorded.entries_)
    if (!entries_.count(k)) items.push_back(k + ": " + shown(v) + " → (no longer set)");
  std::string out;
  for (std::size_t i = 0; i < items.size() && i < max_items; ++i) out += (i ? "; " : "") + items[i];
  if (items.size() > max_items) out += "; and " + std::to_string(items.size() - max_items) + " more";
  return out;
}

}  // namespace drilos::pipeline
