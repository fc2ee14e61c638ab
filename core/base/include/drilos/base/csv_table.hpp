#pragma once
// A small CSV table reader for the text formats (calib's experiment and empirical files,
// drilos-simulate's curve.csv read by the report). A header line of column names,
// comma-separated fields, lines starting with '#' are comments, blank lines are skipped.
// Fields are kept as strings; number() parses one with the file, line and column in the
// message.
#include <filesystem>
#include <string>
#include <vector>

namespace drilos {

struct CsvTable {
  std::string source;                      // file name (for messages)
  std::vector<std::string> header;         // column names, trimmed
  std::vector<std::vector<std::string>> rows;
  std::vector<int> line;                   // 1-based file line of each row
  std::vector<std::string> comments;       // '#' lines, without the '#'

  static CsvTable read(const std::filesystem::path& path);
  static CsvTable parse(const std::string& text, const std::string& source);

  // Column index, or -1.
  int find(const std::string& name) const;
  // Column index; throws naming the file and the expected column.
  int require(const std::string& name) const;
  // Field as a finite double; throws naming file, line and column.
  double number(std::size_t row, int col) const;
  // True when the field is empty (a missing value).
  bool empty(std::size_t row, int col) const;
  const std::string& text(std::size_t row, int col) const { return rows[row][static_cast<std::size_t>(col)]; }
  [[noreturn]] void fail_at(std::size_t row, int col, const std::string& found,
                            const std::string& expected) const;
};

}  // namespace drilos
