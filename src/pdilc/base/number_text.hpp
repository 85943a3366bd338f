#pragma once
// Numbers as text, both ways. Written (exports, TOML documents): the shortest decimal
// that reads back as the same double (std::to_chars), so every value round-trips bit for bit
// and stays readable (3000, not 3000.0000000000005). Refuses NaN and inf: no file ever holds one.
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>

#include "pdilc/base/error.hpp"

namespace pdilc {

inline std::string exact_number(double v, const std::string& what) {
  require(std::isfinite(v), what, " = ", v, ": not finite; refusing to write it");
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// A C floating literal (and a decimal a LinuxCNC INI/HAL parser, strtod, reads exactly): as
// exact_number, with ".0" added when the shortest form looks like an integer, so that a macro
// never turns a division into an integer one.
inline std::string exact_c_double(double v, const std::string& what) {
  std::string s = exact_number(v, what);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

// The whole of `text` read as a number (strtod's syntax, so "inf" and "nan" are read as such and
// the caller can name a non-finite value for what it is); nullopt when the text is empty, starts
// with a blank or has anything after the number. The one reader of numbers typed by users.
inline std::optional<double> number_from_text(const std::string& text) {
  if (text.empty() || text.front() == ' ' || text.front() == '\t') return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return v;
}

// As number_from_text, and finite.
inline std::optional<double> finite_number_from_text(const std::string& text) {
  const auto v = number_from_text(text);
  if (!v || !std::isfinite(*v)) return std::nullopt;
  return v;
}

}  // namespace pdilc
