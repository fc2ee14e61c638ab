#pragma once
// Write-then-rename outputs: a reader never sees a half-written file that looks valid.
//
//   AtomicFile out("run.h5");          // writes go to out.temp_path()
//   ... write out.temp_path() ...
//   out.commit();                      // rename onto run.h5
// If commit() is never reached (exception, interrupt), the temporary is removed. If a writer
// reported that the temporary could not be completed (note_write_failure: a full disk, an
// I/O error found when an HDF5 file was closed), commit() removes it and throws instead, so
// a file under its final name is always complete.
//
// Temporaries are named FINAL.tmp.PID. A process killed with SIGKILL cannot remove its own;
// the next AtomicFile for the same final name removes every FINAL.tmp.PID whose process is
// gone.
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

// A writer that could not complete `path` (e.g. the close of an HDF5 file failed in a
// destructor, where it cannot throw) records it here with the reason; the AtomicFile whose
// temporary it is then refuses to commit. Thread-safe.
void note_write_failure(const std::filesystem::path& path, const std::string& reason);
// The recorded reason for `path` ("" if none), removing the record.
std::string take_write_failure(const std::filesystem::path& path);

// Removes the stale temporaries FINAL.tmp.PID of `final_path` whose process no longer runs
// (left by a killed process). Returns how many were removed.
int remove_stale_temporaries(const std::filesystem::path& final_path);

}  // namespace drilos
