#pragma once
// Numbers and names as text for tables, reports and messages.
#include <cctype>
#include <cstdio>
#include <sstream>
#include <string>

namespace pdilc {

inline std::string format_number(const char* format, double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, value);
  return buf;
}

// `v` with `precision` significant digits in the stream's default notation ("0.184493",
// "1e-05"): how reports and messages print a measured value.
inline std::string significant(double v, int precision = 6) {
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

// `s` in upper case (ASCII): C macro and HAL names.
inline std::string upper_case(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

}  // namespace pdilc
