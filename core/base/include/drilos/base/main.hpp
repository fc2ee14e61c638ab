#pragma once
// The one place an executable turns an exception into its exit status: every drilos main
// runs its body through run_guarded(), which prints "error: <message>" on stderr and returns 1.
// Exceptions of the standard library are translated into the same form: a filesystem error
// names its path and what failed ("error: PATH: OPERATION: found REASON, expected …") instead
// of libstdc++'s "filesystem error: …", and std::bad_alloc reads "out of memory".
#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>
#include <string>

namespace drilos {

// "filesystem error: cannot create directories: Not a directory [a/b]" → its operation
inline std::string filesystem_operation(const std::filesystem::filesystem_error& e) {
  std::string what = e.what();
  const std::string head = "filesystem error: ";
  if (what.compare(0, head.size(), head) == 0) what.erase(0, head.size());
  const std::string reason = e.code().message();
  if (const auto k = what.find(": " + reason); k != std::string::npos) what.resize(k);
  else if (const auto b = what.find(" ["); b != std::string::npos) what.resize(b);
  return what;
}

template <class Body>
int run_guarded(Body&& body) noexcept {
  try {
    return body();
  } catch (const std::filesystem::filesystem_error& e) {
    std::string paths = e.path1().string();
    if (!e.path2().empty()) paths += " → " + e.path2().string();
    std::fprintf(stderr, "error: %s: %s: found %s, expected a readable input and a writable output folder\n",
                 paths.empty() ? "file system" : paths.c_str(), filesystem_operation(e).c_str(),
                 e.code().message().c_str());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory (std::bad_alloc), expected a problem that fits in memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace drilos
