// Reading an input/output log from a delimited text file (io_log.hpp, read_io_log).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/base/size_limits.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/base/utf8.hpp"
#include "pdilc/identification/io_log.hpp"
#include "pdilc/io/csv.hpp"
#include "pdilc/io/delimited_text.hpp"

namespace pdilc::ident {
namespace {

bool all_digits(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

LogColumns parse_log_columns(const std::string& text) {
  const auto parts = split_cells(text, ',');
  require(parts.size() == 3 && std::none_of(parts.begin(), parts.end(),
                                            [](const std::string& p) { return p.empty(); }),
          "--columns \"", text,
          "\": expected three columns T,U,Y (header names or 1-based indexes), e.g. time,torque,3");
  return {parts[0], parts[1], parts[2]};
}

IoLog read_io_log(const std::string& path, std::optional<double> expected_ts_s,
                  const LogColumns& columns) {
  const std::string text = without_byte_order_mark(read_file(path));
  std::istringstream is(text);
  std::string line;
  int lineno = 0, header_line = 0;
  char delim = ',';
  std::vector<std::string> header;
  std::vector<size_t> pick;  // t, u, y
  const std::vector<std::string> roles{"t", "u", "y"}, wanted{columns.t, columns.u, columns.y};
  IoLog log;
  log.name = path;
  std::vector<double>* dest[3] = {&log.t, &log.u, &log.y};
  while (std::getline(is, line)) {
    ++lineno;
    const std::string t = trim_blanks(line);
    if (t.empty() || t[0] == '#') continue;
    if (header.empty()) {
      delim = detect_delimiter(t);
      header = split_cells(t, delim, /*unquote=*/true);
      header_line = lineno;
      std::string found;
      for (size_t j = 0; j < header.size() && j < 8; ++j)
        found += (j ? ", " : "") + quote_cell(header[j]);
      if (header.size() > 8) found += ", ...";
      const std::string context = "header " + quote_cell(t, 80) + " (" +
                                  std::to_string(header.size()) + " columns " + found +
                                  ", delimiter " + delimiter_name(delim) + " detected)";
      for (size_t r = 0; r < 3; ++r) {
        const std::string& w = wanted[r];
        size_t idx = header.size();
        if (all_digits(w)) {
          const long i = std::atol(w.c_str());
          if (i < 1 || i > static_cast<long>(header.size()))
            fail(path, ":", lineno, ": ", context, ": column ", roles[r], " = ", w,
                 " is not a 1-based index of them (1..", header.size(), ")");
          idx = static_cast<size_t>(i - 1);
        } else {
          for (size_t j = 0; j < header.size() && idx == header.size(); ++j)
            if (header[j] == w) idx = j;
          for (size_t j = 0; j < header.size() && idx == header.size(); ++j)
            if (lower(header[j]) == lower(w)) idx = j;
          if (idx == header.size())
            fail(path, ":", lineno, ": ", context, " has no column ", quote_cell(w), " for ",
                 roles[r],
                 ": expected columns t, u, y, or pick them with --columns T,U,Y (names or "
                 "1-based indexes)");
        }
        pick.push_back(idx);
      }
      continue;
    }
    // Counted while reading: a log of millions of rows is refused at the first row beyond the
    // limit, not after all of them are read.
    if (log.size() >= kMaxLogSamples)
      fail(path, ":", lineno, ": sample ", log.size() + 1, ": more than the ", kMaxLogSamples,
           " samples a log may have (the fit's time grows with the samples: identify a part of "
           "the log, or a log sampled more slowly)");
    const auto cells = split_cells(t, delim, /*unquote=*/true);
    if (cells.size() != header.size())
      fail(path, ":", lineno, ": ", cells.size(), " fields: expected ", header.size(),
           " like the header on line ", header_line, " (delimiter ", delimiter_name(delim), ")");
    for (size_t r = 0; r < 3; ++r) {
      std::string cell = cells[pick[r]];
      // A decimal comma, where the delimiter leaves ',' free for it.
      if (delim != ',' && cell.find(',') != std::string::npos &&
          cell.find('.') == std::string::npos)
        std::replace(cell.begin(), cell.end(), ',', '.');
      const std::string col = header[pick[r]] == roles[r]
                                  ? roles[r]
                                  : roles[r] + " (" + quote_cell(header[pick[r]]) + ")";
      const double v = csv_number(cell, path + ":" + std::to_string(lineno) + ": column " + col);
      dest[r]->push_back(v);
    }
    log.lines.push_back(lineno);
  }
  if (header.empty()) fail(path, ": empty file: expected a header naming the columns t, u, y");
  require(log.size() >= 2, path, ": ", log.size(), " data rows: a log needs at least ",
          kMinLogSamples, " (too short)");

  // Timestamp jitter: every step within 2 % of the median step (a gap or a repeated row is
  // named at its line), and every timestamp within 1 % of a step from the least-squares uniform
  // grid t0 + k Ts, whose slope is the sample period.
  const size_t N = log.size();
  std::vector<double> dt;
  for (size_t k = 1; k < N; ++k) dt.push_back(log.t[k] - log.t[k - 1]);
  std::vector<double> sorted = dt;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                   sorted.end());
  const double median = sorted[sorted.size() / 2];
  require(median > 0.0, log.where(1), ": column t: median step ", median,
          " s: expected increasing time");
  for (size_t k = 1; k < N; ++k)
    if (!(std::abs(dt[k - 1] - median) <= 2.0 * kTimeJitter * median))
      fail(log.where(k), ": column t: step ", dt[k - 1],
           " s from the previous row: expected a uniform step of ", median,
           " s (non-uniform time: a gap, a repeated row, or jitter beyond 1 % of the step)");
  double kbar = 0.5 * static_cast<double>(N - 1), tbar = 0.0, skt = 0.0, skk = 0.0;
  for (size_t k = 0; k < N; ++k) tbar += log.t[k];
  tbar /= static_cast<double>(N);
  for (size_t k = 0; k < N; ++k) {
    skt += (static_cast<double>(k) - kbar) * (log.t[k] - tbar);
    skk += (static_cast<double>(k) - kbar) * (static_cast<double>(k) - kbar);
  }
  // Rounded to 10 significant digits (a relative change below 5e-11): the decimal text of the
  // timestamps leaves 1e-16-level residue in the slope.
  log.ts_s = std::stod(format_number("%.10g", skt / skk));
  double worst = 0.0;
  size_t worst_k = 0;
  for (size_t k = 0; k < N; ++k) {
    const double dev = std::abs(log.t[k] - (tbar + (static_cast<double>(k) - kbar) * log.ts_s));
    if (!(dev <= kTimeJitter * median))
      fail(log.where(k), ": column t: ", log.t[k], " s is ", dev,
           " s off the uniform grid of step ", log.ts_s,
           " s: expected within 1 % of the step (non-uniform time: jitter beyond 1 %, gaps or a "
           "drifting clock)");
    if (dev > worst) {
      worst = dev;
      worst_k = k;
    }
  }
  if (expected_ts_s) {
    require(std::isfinite(*expected_ts_s) && *expected_ts_s > 0.0, "--ts = ", *expected_ts_s,
            ": expected a sample period > 0 [s]");
    require(std::abs(log.ts_s - *expected_ts_s) <= kTimeJitter * *expected_ts_s, log.where(1),
            ": column t: sample period ", log.ts_s, " s: expected ", *expected_ts_s, " s (--ts)");
    log.ts_s = *expected_ts_s;
  }
  if (worst > 1e-6 * median) {
    std::ostringstream w;
    w.precision(3);
    w << "timestamps jitter: up to " << worst << " s (" << 100.0 * worst / median
      << " % of the step, at " << log.where(worst_k)
      << ") off the uniform grid; the nominal Ts = " << std::setprecision(9) << log.ts_s
      << " s is used";
    log.warnings.push_back(w.str());
  }
  validate_io_log(log);
  return log;
}

}  // namespace pdilc::ident
