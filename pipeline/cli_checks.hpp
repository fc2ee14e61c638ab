#pragma once
// Command-line checks shared by the mains (CLI11 validators run on the text before it is
// converted). CLI11 alone reads "1e20" for an integer option as a number and saturates it
// to 2^63 − 1; Integer(lo, hi) accepts only a plain decimal integer in [lo, hi].
#include <charconv>
#include <cstdio>
#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

namespace drilos::cli {

inline CLI::Validator Integer(std::int64_t lo, std::int64_t hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        std::int64_t v = 0;
        const char* b = text.data();
        const char* e = b + text.size();
        const auto r = std::from_chars(b, e, v);
        if (text.empty() || r.ec != std::errc() || r.ptr != e || v < lo || v > hi)
          return "found '" + text + "', expected an integer in " + range;
        return "";
      },
      "INT in " + range);
}

// Seeds: 0 … 2^63 − 1 (stored as a signed 64-bit HDF5 attribute).
inline CLI::Validator Seed() { return Integer(0, INT64_MAX); }

// Parses the command line: -1 to go on, else the exit status (0 after --help or --version;
// 1 after "error: command line: …", the house form, where CLI11 alone exits 105–109).
inline int parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
    return -1;
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: command line: %s\n", e.what());
    return 1;
  }
}

}  // namespace drilos::cli
