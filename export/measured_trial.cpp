#include "pdilc/export/measured_trial.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/utf8.hpp"
#include "pdilc/export/linuxcnc_check.hpp"
#include "pdilc/io/csv.hpp"
#include "pdilc/io/delimited_text.hpp"

namespace pdilc {
namespace {

// The first line that is neither blank nor a comment ("" for none).
std::string first_content_line(const std::string& text) {
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) {
    const std::string t = trim_blanks(line);
    if (!t.empty() && t[0] != '#') return t;
  }
  return "";
}

MeasuredTrial read_csv_trial(const std::string& path, const std::string& text,
                             const std::string& header_line, const Trajectory& tr) {
  const std::vector<std::string> plain{"t", "x", "y"};
  const std::vector<std::string> with_ref{"t", "x", "y", "x_ref", "y_ref"};
  const bool ref = split_cells(header_line, ',') == with_ref;
  // A header other than the two is named by the reader, with the plain form expected.
  const CsvColumns csv = parse_numeric_csv(text, path, ref ? with_ref : plain);
  const std::size_t n = tr.size();
  require(csv.rows() == n, path, ": ", csv.rows(), " samples: expected ", n,
          " (one per sample of the config's trajectory ", tr.name, ")");
  require_uniform_time(csv, path, tr.ts_s, 1);
  require(std::abs(csv.columns[0][0]) <= 1e-6 * tr.ts_s, path, ":", csv.lines[0],
          ": column t: the trial starts at ", csv.columns[0][0],
          " s: expected 0 (sample k at t = k Ts)");
  MeasuredTrial m;
  m.path = path;
  m.lines = csv.lines;
  for (int a = 0; a < 2; ++a) {
    m.y[a] = csv.columns[1 + a];
    if (ref) m.ref[a] = csv.columns[3 + a];
  }
  return m;
}

}  // namespace

MeasuredTrial read_measured_trial(const std::string& path, const Trajectory& tr,
                                  double um_per_unit) {
  const std::string text = read_file(path);
  const std::string first = first_content_line(text);
  require(!first.empty(), path, ": empty file: expected a HAL record (halsampler -t: \"k pos_x ",
          "pos_y u_x u_y\") or a CSV with the header t,x,y[,x_ref,y_ref]");
  if (first[0] == 't' || first[0] == 'T' || first.find(',') != std::string::npos)
    return read_csv_trial(path, text, first, tr);
  const HalRecord rec = read_hal_record(path, tr.size());
  MeasuredTrial m;
  m.path = path;
  for (int a = 0; a < 2; ++a) {
    m.y[a] = rec.pos[a];
    for (double& v : m.y[a]) v *= um_per_unit;
  }
  // halsampler writes one line per period and nothing else: sample k is on line k + 1.
  for (std::size_t k = 0; k < rec.size(); ++k) m.lines.push_back(static_cast<int>(k) + 1);
  return m;
}

double default_reference_tolerance_um(const Trajectory& tr) {
  double travel = 0.0;
  for (const auto* v : {&tr.x, &tr.y}) {
    if (v->empty()) continue;
    const auto mm = std::minmax_element(v->begin(), v->end());
    travel = std::max(travel, *mm.second - *mm.first);
  }
  return std::max(1e-6 * travel, 1e-3);
}

void require_reference_matches(const MeasuredTrial& m, const Trajectory& tr, double tol) {
  if (!m.has_reference()) return;
  double worst = -1.0;
  int worst_axis = 0;
  std::size_t worst_k = 0;
  for (int a = 0; a < 2; ++a) {
    const std::vector<double>& r = a == 0 ? tr.x : tr.y;
    for (std::size_t k = 0; k < m.size(); ++k) {
      const double d = std::abs(m.ref[a][k] - r[k]);
      if (d > worst) worst = d, worst_axis = a, worst_k = k;
    }
  }
  const char* ax = worst_axis == 0 ? "x" : "y";
  const std::vector<double>& r = worst_axis == 0 ? tr.x : tr.y;
  require(worst <= tol, m.path, ":", m.lines[worst_k], ": sample ", worst_k, ": ", ax,
          "_ref = ", m.ref[worst_axis][worst_k], " µm deviates from the config's trajectory ",
          tr.name, " (", r[worst_k], " µm) by ", worst, " µm, the largest deviation: expected ",
          "at most ", tol, " µm (record the trajectory and tune on it: pdilc tune --trajectory)");
}

}  // namespace pdilc
