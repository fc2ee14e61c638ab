#pragma once
// An advisory lock on an output folder, so that two drilos processes never work in one
// folder at once (each would redo the other's simulations and overwrite its files).
//
//   FolderLock lock(out_dir);   // throws drilos::Error naming the folder if it is taken
//
// The lock is flock(2) on DIR/.drilos.lock, which also records the holder's pid. The kernel
// releases it when the holder exits, however it exits (kill -9 included), so a stale lock
// file never blocks a later run.
#include <filesystem>

namespace drilos {

class FolderLock {
 public:
  explicit FolderLock(const std::filesystem::path& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  static constexpr const char* kFileName = ".drilos.lock";

 private:
  int fd_ = -1;
};

}  // namespace drilos
