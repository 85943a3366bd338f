// QFilterSpec: the text form of a Q filter ("none", "forget:F", "lowpass:ORDER:HZ[:F]") and its
// validation against a sampling rate.
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/learning/q_filter.hpp"

namespace pdilc {
namespace {

const char* kSyntax =
    "expected none, forget:F or lowpass:ORDER:HZ[:F] (e.g. forget:0.99, lowpass:2:50, "
    "lowpass:2:50:0.99)";

bool parse_double(const std::string& s, double& out) {
  const auto v = finite_number_from_text(s);
  if (v) out = *v;
  return v.has_value();
}

bool parse_int(const std::string& s, int& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size() || v < -1000000 || v > 1000000) return false;
  out = static_cast<int>(v);
  return true;
}

// Shortest decimal text that parses back to the same double.
std::string shortest(double v) {
  for (int p = 6; p <= 17; ++p) {
    std::ostringstream os;
    os.precision(p);
    os << v;
    double back = 0.0;
    if (parse_double(os.str(), back) && back == v) return os.str();
  }
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

}  // namespace

QFilterSpec QFilterSpec::parse(const std::string& text) {
  QFilterSpec s;
  const auto parts = split(text, ':');
  if (text == "none") return s;
  if (parts[0] == "forget") {
    require(parts.size() == 2, "--q ", text, ": ", kSyntax);
    require(parse_double(parts[1], s.forgetting), "--q ", text, ": \"", parts[1],
            "\" is not a number (forget:F, 0 < F <= 1)");
    s.kind = Kind::forgetting;
    return s;
  }
  if (parts[0] == "lowpass") {
    require(parts.size() == 3 || parts.size() == 4, "--q ", text, ": ", kSyntax);
    require(parse_int(parts[1], s.order), "--q ", text, ": order \"", parts[1],
            "\" is not an integer (lowpass:ORDER:HZ, ORDER 1..8)");
    require(parse_double(parts[2], s.cutoff_hz), "--q ", text, ": cutoff \"", parts[2],
            "\" is not a number (lowpass:ORDER:HZ, HZ in Hz)");
    if (parts.size() == 4)
      require(parse_double(parts[3], s.forgetting), "--q ", text, ": DC gain \"", parts[3],
              "\" is not a number (lowpass:ORDER:HZ:F, 0 < F <= 1)");
    s.kind = Kind::lowpass;
    return s;
  }
  fail("--q ", text, ": ", kSyntax);
}

std::string QFilterSpec::to_string() const {
  switch (kind) {
    case Kind::identity:
      return "none";
    case Kind::forgetting:
      return "forget:" + shortest(forgetting);
    case Kind::lowpass:
      return "lowpass:" + std::to_string(order) + ":" + shortest(cutoff_hz) +
             (forgetting == 1.0 ? std::string() : ":" + shortest(forgetting));
  }
  return "none";
}

void QFilterSpec::validate(double fs) const {
  require(std::isfinite(fs) && fs > 0.0, "Q filter: sample rate ", fs, " Hz: expected > 0");
  switch (kind) {
    case Kind::identity:
      return;
    case Kind::forgetting:
      require(std::isfinite(forgetting) && forgetting > 0.0 && forgetting <= 1.0, "--q ",
              to_string(), ": forgetting factor ", forgetting, ": expected 0 < F <= 1");
      return;
    case Kind::lowpass: {
      require(order >= 1 && order <= 8, "--q ", to_string(), ": Butterworth order ", order,
              ": expected 1..8");
      require(std::isfinite(cutoff_hz) && cutoff_hz > 0.0, "--q ", to_string(), ": cutoff ",
              cutoff_hz, " Hz: expected > 0");
      require(std::isfinite(forgetting) && forgetting > 0.0 && forgetting <= 1.0, "--q ",
              to_string(), ": DC gain (forgetting factor) ", forgetting,
              ": expected 0 < F <= 1 (lowpass:ORDER:HZ:F)");
      const double nyquist = fs / 2.0;
      require(cutoff_hz < nyquist, "--q ", to_string(), ": cutoff ", cutoff_hz,
              " Hz is at or above the Nyquist frequency ", nyquist, " Hz (sample rate ", fs,
              " Hz): expected 0 < cutoff < ", nyquist, " Hz");
      return;
    }
  }
}

}  // namespace pdilc
