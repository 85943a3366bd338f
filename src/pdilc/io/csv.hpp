#pragma once
// Numeric CSV files with a fixed header (trajectories "t,x,y", logs "t,u,y"). Every problem is
// an error naming the file, the line and the column.
#include <string>
#include <vector>

namespace pdilc {

struct CsvColumns {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;  // columns[j][i]: row i of column j
  std::vector<int> lines;                    // file line of each row (1-based)
  std::size_t rows() const { return columns.empty() ? 0 : columns[0].size(); }
};

// The number in one cell of a CSV file or log, `where` naming it ("FILE:LINE: column x"): plain
// decimal text only ("-1.5", "2e-3", ".5"), finite. Hexadecimal ("0x1f"), "inf", "nan" and
// the other forms strtod reads are refused, as are numbers beyond the range of a double; the
// message quotes the cell on one line, shortened (quote_cell() of base/utf8.hpp).
double csv_number(const std::string& cell, const std::string& where);

// Reads a CSV whose header is exactly `header` (e.g. {"t","x","y"}); values must be finite.
CsvColumns read_numeric_csv(const std::string& path, const std::vector<std::string>& header);
CsvColumns parse_numeric_csv(const std::string& text, const std::string& name,
                             const std::vector<std::string>& header);

// Checks that column 0 is a uniform time base starting anywhere with step `ts_s` (relative
// tolerance 1e-6 of ts_s) and has at least `min_rows` rows; throws naming the first bad line.
void require_uniform_time(const CsvColumns& csv, const std::string& name, double ts_s,
                          std::size_t min_rows);

// Writes columns as CSV (header line, then rows), atomically. Every value must be finite.
void write_csv(const std::string& path, const std::vector<std::string>& header,
               const std::vector<const std::vector<double>*>& columns,
               const std::string& comment = "");

}  // namespace pdilc
