#include "pdilc/io/delimited_text.hpp"

#include <algorithm>
#include <sstream>

namespace pdilc {

std::string trim_blanks(const std::string& s) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  size_t a = 0, b = s.size();
  while (a < b && blank(s[a])) ++a;
  while (b > a && blank(s[b - 1])) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> split_cells(const std::string& line, char delimiter, bool unquote) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, delimiter)) {
    std::string t = trim_blanks(cell);
    if (unquote && t.size() >= 2 && t.front() == '"' && t.back() == '"')
      t = t.substr(1, t.size() - 2);
    out.push_back(t);
  }
  if (!line.empty() && line.back() == delimiter) out.push_back("");
  return out;
}

char detect_delimiter(const std::string& header_line) {
  char best = ',';
  long most = 0;
  for (char d : {'\t', ';', ','}) {
    const long c = std::count(header_line.begin(), header_line.end(), d);
    if (c > most) {
      most = c;
      best = d;
    }
  }
  return best;
}

std::string delimiter_name(char delimiter) {
  return delimiter == '\t' ? "tab" : std::string("'") + delimiter + "'";
}

std::string join_cells(const std::vector<std::string>& cells) {
  std::string s;
  for (size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + cells[i];
  return s;
}

std::string without_byte_order_mark(std::string text) {
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
  return text;
}

}  // namespace pdilc
