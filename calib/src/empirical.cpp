// empirical.csv reading and writing (layout in empirical.hpp).
#include "drilos/calib/empirical.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "drilos/base/csv_table.hpp"
#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"

namespace drilos::calib {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string field(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

}  // namespace

std::vector<MacroParameters> read_empirical_csv(const std::filesystem::path& path) {
  const auto t = CsvTable::read(path);
  // Required columns, in any order
  const int c_source = t.require("source"), c_treat = t.require("treatment"),
            c_n = t.require("n_samples");
  const char* names[8] = {"a_per_Pa", "a_se_per_Pa", "b_per_Pa", "b_se_per_Pa",
                          "c",        "c_se",        "x_star_Pa", "x_star_se_Pa"};
  int cols[8];
  for (int i = 0; i < 8; ++i) cols[i] = t.require(names[i]);
  std::vector<MacroParameters> rows;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    MacroParameters m;
    m.source = t.text(r, c_source);
    m.treatment = t.text(r, c_treat);
    if (m.treatment.empty()) t.fail_at(r, c_treat, "an empty field", "a treatment name");
    if (!t.empty(r, c_n)) {
      const double n = t.number(r, c_n);
      if (n < 1 || n != std::floor(n)) t.fail_at(r, c_n, field(n), "a positive integer");
      m.n_samples = static_cast<int>(n);
    }
    double v[8];
    for (int i = 0; i < 8; ++i) v[i] = t.empty(r, cols[i]) ? kNaN : t.number(r, cols[i]);
    m.a = v[0]; m.se_a = v[1]; m.b = v[2]; m.se_b = v[3];
    m.c = v[4]; m.se_c = v[5]; m.x_star = v[6]; m.se_x_star = v[7];
    // Means of a, b, c are required; standard errors must not be negative
    for (int i = 0; i < 6; i += 2)
      if (std::isnan(v[i])) t.fail_at(r, cols[i], "an empty field", "the mean value");
    for (int i = 1; i < 8; i += 2)
      if (v[i] < 0) t.fail_at(r, cols[i], field(v[i]), "a standard error >= 0");
    rows.push_back(m);
  }
  if (rows.empty()) fail(path.string(), "", "no data rows", "at least one treatment");
  return rows;
}

void write_empirical_csv(const std::filesystem::path& path, const std::vector<MacroParameters>& rows,
                         const std::vector<std::string>& comments) {
  std::ostringstream out;
  for (const auto& c : comments) out << "# " << c << '\n';
  out << "source,treatment,n_samples,a_per_Pa,a_se_per_Pa,b_per_Pa,b_se_per_Pa,c,c_se,x_star_Pa,"
         "x_star_se_Pa\n";
  for (const auto& m : rows)
    out << m.source << ',' << m.treatment << ',' << (m.n_samples > 0 ? std::to_string(m.n_samples) : "")
        << ',' << field(m.a) << ',' << field(m.se_a) << ',' << field(m.b) << ',' << field(m.se_b)
        << ',' << field(m.c) << ',' << field(m.se_c) << ',' << field(m.x_star) << ','
        << field(m.se_x_star) << '\n';
  write_text_atomic(path, out.str());
}

const MacroParameters& find_row(const std::vector<MacroParameters>& rows, const std::string& source,
                                const std::string& treatment, const std::string& file) {
  const MacroParameters* hit = nullptr;
  int n_hits = 0;
  std::string have;
  for (const auto& m : rows) {
    have += (have.empty() ? "" : ", ") + m.source + "/" + m.treatment;
    if (m.treatment == treatment && (source.empty() || m.source == source)) {
      hit = &m;
      ++n_hits;
    }
  }
  if (n_hits > 1)
    fail(file, "treatment '" + treatment + "'",
         std::to_string(n_hits) + " rows (source/treatment: " + have + ")", "one; name the source");
  if (!hit)
    fail(file, "", "rows " + have,
         "a row with treatment '" + treatment + "'" + (source.empty() ? "" : " and source '" + source + "'"));
  return *hit;
}

}  // namespace drilos::calib
