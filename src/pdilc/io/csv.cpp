#include "pdilc/io/csv.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/base/utf8.hpp"
#include "pdilc/io/delimited_text.hpp"

namespace pdilc {
namespace {

// Whether `s` is a decimal number: [+-] digits [. digits] [(e|E) [+-] digits], with at least
// one digit before the exponent.
bool is_decimal(const std::string& s) {
  const auto digits = [&](std::size_t& i) {
    const std::size_t from = i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    return i - from;
  };
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t mantissa = digits(i);
  if (i < s.size() && s[i] == '.') mantissa += digits(++i);
  if (mantissa == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    if (digits(i) == 0) return false;
  }
  return i == s.size();
}

}  // namespace

double csv_number(const std::string& cell, const std::string& where) {
  if (!is_decimal(cell)) {
    const auto v = number_from_text(cell);  // what strtod would have made of it
    if (!v) fail(where, ": ", quote_cell(cell), " is not a number");
    if (!std::isfinite(*v)) fail(where, ": ", quote_cell(cell), ": expected a finite number");
    fail(where, ": ", quote_cell(cell),
         " is not a decimal number (hexadecimal and other forms are not accepted)");
  }
  const auto v = number_from_text(cell);
  if (!v || !std::isfinite(*v))
    fail(where, ": ", quote_cell(cell), ": expected a finite number (a double reaches 1.8e308)");
  return *v;
}

CsvColumns parse_numeric_csv(const std::string& text, const std::string& name,
                             const std::vector<std::string>& header) {
  CsvColumns csv;
  csv.names = header;
  csv.columns.assign(header.size(), {});
  std::istringstream is(without_byte_order_mark(text));
  std::string line;
  int lineno = 0;
  bool have_header = false;
  while (std::getline(is, line)) {
    ++lineno;
    const std::string t = trim_blanks(line);
    if (t.empty() || t[0] == '#') continue;
    const auto cells = split_cells(t, ',');
    if (!have_header) {
      if (cells != header)
        fail(name, ":", lineno, ": header is ", quote_cell(t, 80), ": expected exactly \"",
             join_cells(header), "\"");
      have_header = true;
      continue;
    }
    if (cells.size() != header.size())
      fail(name, ":", lineno, ": ", cells.size(), " fields: expected ", header.size(), " (",
           join_cells(header), ")");
    for (size_t j = 0; j < cells.size(); ++j)
      csv.columns[j].push_back(
          csv_number(cells[j], name + ":" + std::to_string(lineno) + ": column " + header[j]));
    csv.lines.push_back(lineno);
  }
  if (!have_header) fail(name, ": empty file: expected a header \"", join_cells(header), "\"");
  return csv;
}

CsvColumns read_numeric_csv(const std::string& path, const std::vector<std::string>& header) {
  return parse_numeric_csv(read_file(path), path, header);
}

void require_uniform_time(const CsvColumns& csv, const std::string& name, double ts_s,
                          std::size_t min_rows) {
  const size_t n = csv.rows();
  if (n < min_rows) fail(name, ": ", n, " data rows: expected at least ", min_rows, " (too short)");
  const auto& t = csv.columns[0];
  for (size_t i = 1; i < n; ++i) {
    const double dt = t[i] - t[i - 1];
    if (std::abs(dt - ts_s) > 1e-6 * ts_s + 1e-9 * std::abs(t[i]))
      fail(name, ":", csv.lines[i], ": column ", csv.names[0], ": step ", dt,
           " s from the previous row: expected a uniform step of ", ts_s, " s");
  }
}

void write_csv(const std::string& path, const std::vector<std::string>& header,
               const std::vector<const std::vector<double>*>& columns, const std::string& comment) {
  require(header.size() == columns.size(), "write_csv: header and columns differ in size");
  const size_t n = columns.empty() ? 0 : columns[0]->size();
  std::ostringstream os;
  os.precision(12);
  if (!comment.empty()) {
    std::istringstream cs(comment);
    std::string l;
    while (std::getline(cs, l)) os << "# " << l << "\n";
  }
  os << join_cells(header) << "\n";
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < columns.size(); ++j) {
      const double v = (*columns[j])[i];
      require(std::isfinite(v), path, ": column ", header[j], " row ", i,
              " is not finite; refusing to write");
      os << (j ? "," : "") << v;
    }
    os << "\n";
  }
  write_file_atomic(path, os.str());
}

}  // namespace pdilc
