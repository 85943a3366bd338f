#pragma once
// The cells of one line of a delimited text file (CSV trajectories, logs with ',', ';' or tab),
// the one tokeniser behind every table pdilc reads. Cells are trimmed of spaces, tabs and a
// carriage return (files written on Windows); a trailing delimiter is an empty last cell, so that
// a missing value is counted, not silently dropped.
#include <string>
#include <vector>

namespace pdilc {

// `s` without leading and trailing spaces, tabs and carriage returns.
std::string trim_blanks(const std::string& s);

// The cells of `line` split at `delimiter`, each trimmed; with `unquote`, a cell wrapped in
// double quotes loses them (spreadsheet exports quote their header names).
std::vector<std::string> split_cells(const std::string& line, char delimiter, bool unquote = false);

// The delimiter a header line uses most: tab, ';' or ',' (in that order on a tie; ',' when the
// line has none, a one-column file).
char detect_delimiter(const std::string& header_line);

// "tab" or "','": how messages name a delimiter.
std::string delimiter_name(char delimiter);

// The cells joined with ',' (how messages quote an expected header).
std::string join_cells(const std::vector<std::string>& cells);

// `text` without a leading UTF-8 byte-order mark (spreadsheet programs write one).
std::string without_byte_order_mark(std::string text);

}  // namespace pdilc
