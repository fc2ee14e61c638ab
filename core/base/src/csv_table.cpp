// CSV table reader (drilos/base/csv_table.hpp).
#include "drilos/base/csv_table.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "drilos/base/error.hpp"

namespace drilos {
namespace {

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(trim(field));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

CsvTable CsvTable::read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path.string(), "", "cannot open for reading", "a readable CSV file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), path.string());
}

CsvTable CsvTable::parse(const std::string& text, const std::string& source) {
  CsvTable t;
  t.source = source;
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  bool have_header = false;
  while (std::getline(in, raw)) {
    ++line_no;
    const std::string line = trim(raw);
    // Comments and blank lines
    if (line.empty()) continue;
    if (line[0] == '#') {
      t.comments.push_back(trim(line.substr(1)));
      continue;
    }
    // The first other line is the header
    if (!have_header) {
      t.header = split(line);
      have_header = true;
      continue;
    }
    auto fields = split(line);
    if (fields.size() != t.header.size())
      fail(source, "line " + std::to_string(line_no),
           std::to_string(fields.size()) + " fields",
           std::to_string(t.header.size()) + " (one per header column)");
    t.rows.push_back(std::move(fields));
    t.line.push_back(line_no);
  }
  if (!have_header) fail(source, "", "no header line", "a line of column names");
  return t;
}

int CsvTable::find(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

int CsvTable::require(const std::string& name) const {
  const int i = find(name);
  if (i < 0) {
    std::string cols;
    for (const auto& h : header) cols += (cols.empty() ? "" : ",") + h;
    fail(source, "header", "columns '" + cols + "'", "a column '" + name + "'");
  }
  return i;
}

bool CsvTable::empty(std::size_t row, int col) const { return text(row, col).empty(); }

double CsvTable::number(std::size_t row, int col) const {
  const std::string& s = text(row, col);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v))
    fail_at(row, col, "'" + s + "'", "a finite number");
  return v;
}

void CsvTable::fail_at(std::size_t row, int col, const std::string& found,
                       const std::string& expected) const {
  fail(source, "line " + std::to_string(line[row]) + ", column '" + header[static_cast<std::size_t>(col)] + "'",
       found, expected);
}

}  // namespace drilos
