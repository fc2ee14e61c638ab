#pragma once
// The identity of a stage output: the settings and inputs it was made from, as flat
// "section.key = value" lines (settings from their TOML writers, inputs as file hashes).
// `drilos run` stores one per stage output (DIR/identity/<stage>.toml, written right after
// the output) and compares it with the current one before it skips a stage, so a changed key
// is never answered with a stale result:
//
//   Identity id;
//   id.add_toml(core::packing_settings_toml(preset.packing));   // [packing] … → packing.…
//   id.add("input.packing", core::file_hash(packing_file));
//   const auto diff = id.differences(Identity::load(file));      // "packing.seed: 1 → 7"
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace drilos::pipeline {

class Identity {
 public:
  // Adds every "key = value" of a TOML text, keys prefixed by their [table] headers
  // (comments and blank lines ignored). A key added twice keeps its last value.
  void add_toml(const std::string& toml_text, const std::string& prefix = "");
  void add(const std::string& key, const std::string& value) { entries_[key] = value; }

  std::string text() const;    // the lines, sorted by key (what the identity file holds)
  std::string hash() const;    // FNV-1a of text(), 16 hex digits
  const std::map<std::string, std::string>& entries() const { return entries_; }

  // Parses text() back ("" and '#' lines ignored).
  static Identity parse(const std::string& text);
  // The identity stored at `path`, or nothing when the file is absent or unreadable.
  static std::optional<Identity> load(const std::filesystem::path& path);
  void save(const std::filesystem::path& path) const;  // atomic

  // "key: OLD → NEW" for each key whose value differs from `recorded` (added and removed
  // keys too), at most `max_items` of them and a count of the rest; "" when identical.
  std::string differences(const Identity& recorded, std::size_t max_items = 6) const;

 private:
  std::map<std::string, std::string> entries_;
};

}  // namespace drilos::pipeline
