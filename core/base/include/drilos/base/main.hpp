#pragma once
// The one place an executable turns an exception into its exit status: every drilos main
// runs its body through run_guarded(), which prints "error: <message>" on stderr and returns 1.
#include <cstdio>
#include <exception>

namespace drilos {

template <class Body>
int run_guarded(Body&& body) noexcept {
  try {
    return body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace drilos
