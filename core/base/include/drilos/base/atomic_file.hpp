#pragma once
// Write-then-rename outputs: a reader never sees a half-written file that looks valid.
//
//   AtomicFile out("run.h5");          // writes go to out.temp_path()
//   ... write out.temp_path() ...
//   out.commit();                      // rename onto run.h5
// If commit() is never reached (exception, interrupt), the temporary is removed.
#include <filesystem>
#include <string>

namespace drilos {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path final_path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& final_path() const { return final_; }
  void commit();  // atomic rename temp -> final; throws drilos::Error on failure

 private:
  std::filesystem::path final_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

// Writes `text` to `path` atomically.
void write_text_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace drilos
