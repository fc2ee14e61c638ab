#pragma once
// Strict TOML reading: every key a program reads is marked, and finish() rejects any key
// left unread, so a mistyped key is an error that names the file and the key, never a
// silently ignored default.
//
//   auto doc = ConfigFile::load("data/presets/ci.toml");
//   auto pk = doc.table("packing");                  // a section, empty if absent
//   double phi = pk.get("porosity", 0.42);           // optional, with default
//   int n = pk.require<int64_t>("n_coarse");         // required
//   doc.finish();                                    // throws on unknown keys
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace toml { inline namespace v3 { class table; } }

namespace drilos {

class ConfigTable;

class ConfigFile {
 public:
  static ConfigFile load(const std::filesystem::path& path);
  static ConfigFile parse(const std::string& text, const std::string& source_name);
  ~ConfigFile();
  ConfigFile(ConfigFile&&) noexcept;
  ConfigFile& operator=(ConfigFile&&) noexcept;

  const std::string& source() const { return source_; }
  ConfigTable root();
  ConfigTable table(const std::string& name);  // top-level section; empty if absent
  bool has(const std::string& name) const;
  // Throws drilos::Error listing every key never read, "file: key 'a.b': unknown key".
  void finish() const;
  // The same, limited to the keys of one top-level section (e.g. "packing"): a stage that
  // reads only its own section checks it strictly and leaves the others to their stages.
  void finish_section(const std::string& name) const;

 private:
  ConfigFile() = default;
  std::string source_;
  std::unique_ptr<toml::table> table_;
  std::shared_ptr<std::vector<std::string>> read_keys_;
};

class ConfigTable {
 public:
  bool has(const std::string& key) const;
  // Supported T: double, int64_t, bool, std::string, std::vector<double>, std::vector<std::string>.
  // Integers are accepted where a double is expected; everything else is a type error.
  template <class T> T get(const std::string& key, const T& fallback) const;
  template <class T> T require(const std::string& key) const;
  double get(const std::string& key, double fallback) const { return get<double>(key, fallback); }
  ConfigTable sub(const std::string& name) const;  // nested table; empty if absent
  const std::string& prefix() const { return prefix_; }
  const std::string& source() const { return *source_; }
  // Error naming the file and this table's key: "file: key 'packing.porosity': ...".
  [[noreturn]] void fail(const std::string& key, const std::string& found,
                         const std::string& expected) const;

 private:
  friend class ConfigFile;
  const toml::table* table_ = nullptr;
  std::string prefix_;
  const std::string* source_ = nullptr;
  std::shared_ptr<std::vector<std::string>> read_keys_;
  void mark(const std::string& key) const;
};

}  // namespace drilos
