// Failure paths of the base layer: a full disk at an HDF5 close, HDF5's error printing on
// worker threads, temporaries of killed processes, the folder lock, and main's translation
// of standard-library exceptions (issue 13).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/folder_lock.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/base/main.hpp"

namespace fs = std::filesystem;
using namespace drilos;

namespace {

fs::path fresh_dir(const std::string& name) {
  auto d = fs::temp_directory_path() / ("drilos_reliability_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Runs `body` in a child process whose files may not exceed `max_bytes` (a full disk:
// writes past it fail with EFBIG; SIGXFSZ ignored). Returns the child's exit status.
template <class Body>
int in_child_with_file_limit(std::size_t max_bytes, Body body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit lim{static_cast<rlim_t>(max_bytes), static_cast<rlim_t>(max_bytes)};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    int code = 0;
    try {
      code = body();
    } catch (...) {
      code = 99;
    }
    ::_exit(code);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

// An HDF5 file larger than the space left: the writer's destructor cannot throw, so the
// failed close must stop the commit; no file under the final name, no temporary left, and
// the process exits normally (HDF5's own exit handler used to crash on the half-closed file).
TEST(FullDisk, Hdf5FileThatDoesNotFitIsNeverCommitted) {
  const auto dir = fresh_dir("h5");
  const auto path = dir / "big.h5";
  const int status = in_child_with_file_limit(16 * 1024, [&] {
    try {
      AtomicFile out(path);
      {
        auto f = h5::File::create(out.temp_path());
        f.write("x", std::vector<double>(20000, 1.5), "m");  // 160 kB > 16 kB
      }
      out.commit();
    } catch (const Error& e) {
      const std::string m = e.what();
      // Named after the final file, not the temporary
      if (m.find("big.h5") == std::string::npos || m.find(".tmp.") != std::string::npos) return 3;
      return 0;
    }
    return 2;  // committed: the bug
  });
  EXPECT_EQ(status, 0) << "2: committed an incomplete file, 3: message without the file name, >128: crashed";
  EXPECT_FALSE(fs::exists(path));
  for (const auto& e : fs::directory_iterator(dir)) ADD_FAILURE() << "left behind: " << e.path();
}

// Metadata (groups, attributes) stays in HDF5's cache until the file is closed: on a full
// disk the close is the first call that fails, and it must say so.
TEST(FullDisk, ExplicitCloseOfAWrittenFileThrows) {
  const auto dir = fresh_dir("close");
  const int status = in_child_with_file_limit(4 * 1024, [&] {
    auto f = h5::File::create(dir / "a.h5");
    for (int g = 0; g < 200; ++g) {
      std::string name = std::to_string(g);
      name.insert(name.begin(), 'g');  // (not "g" + …: GCC 12's false -Wrestrict, bug 105329)
      f.create_group(name);
    }
    try {
      f.close();
    } catch (const Error&) {
      return 0;
    }
    return 2;
  });
  EXPECT_EQ(status, 0);
}

TEST(FullDisk, TextFileThatDoesNotFitIsNeverCommitted) {
  const auto dir = fresh_dir("text");
  const int status = in_child_with_file_limit(4 * 1024, [&] {
    try {
      write_text_atomic(dir / "t.toml", std::string(100000, 'x'));
    } catch (const Error&) {
      return 0;
    }
    return 2;
  });
  EXPECT_EQ(status, 0);
  EXPECT_FALSE(fs::exists(dir / "t.toml"));
  for (const auto& e : fs::directory_iterator(dir)) ADD_FAILURE() << "left behind: " << e.path();
}

// HDF5's automatic error printing is per thread: a sweep worker opening a bad file must not
// print the library's HDF5-DIAG stack (drilos reports the error itself).
TEST(H5, ErrorsOnAWorkerThreadPrintNoHdf5Diagnostics) {
  const auto dir = fresh_dir("diag");
  std::ofstream(dir / "not.h5") << "not an HDF5 file\n";
  testing::internal::CaptureStderr();
  std::thread t([&] { EXPECT_THROW(h5::File::open(dir / "not.h5"), Error); });
  t.join();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(err.find("HDF5-DIAG"), std::string::npos) << err;
}

// kill -9 leaves FINAL.tmp.PID; the next writer of FINAL removes it (its process is gone),
// and leaves a temporary of a live process and files of other names alone.
TEST(AtomicFile, StaleTemporaryOfAKilledProcessIsRemoved) {
  const auto dir = fresh_dir("stale");
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);  // a pid whose process is gone
  const auto stale = dir / ("packing.h5.tmp." + std::to_string(dead));
  const auto live = dir / ("packing.h5.tmp." + std::to_string(::getppid()));
  const auto other = dir / "packing.h5.tmp.notapid";
  for (const auto& p : {stale, live, other}) std::ofstream(p) << "x";
  write_text_atomic(dir / "packing.h5", "whole");
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
}

TEST(FolderLock, SecondHolderIsRefusedUntilTheFirstReleases) {
  const auto dir = fresh_dir("lock");
  {
    FolderLock first(dir);
    try {
      FolderLock second(dir);
      FAIL() << "two locks on one folder";
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(dir.string()), std::string::npos) << m;
      EXPECT_NE(m.find("in use by another drilos process (pid " + std::to_string(::getpid()) + ")"), std::string::npos) << m;
    }
  }
  EXPECT_NO_THROW(FolderLock again(dir));
}

TEST(RunGuarded, FilesystemErrorIsNamedNotRaw) {
  const auto dir = fresh_dir("fs");
  std::ofstream(dir / "file") << "x";
  testing::internal::CaptureStderr();
  const int rc = run_guarded([&] {
    fs::create_directories(dir / "file" / "sub");
    return 0;
  });
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(rc, 1);
  EXPECT_EQ(err.rfind("error: " + (dir / "file" / "sub").string() + ": ", 0), 0u) << err;
  EXPECT_EQ(err.find("filesystem error"), std::string::npos) << err;
  EXPECT_NE(err.find("found Not a directory"), std::string::npos) << err;
}
