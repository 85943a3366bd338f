#pragma once
// PID gains. The feedback law (README, "Loop semantics") has LinuxCNC's pid form:
//   u(k) = Kp e(k) + Ki Ts sum_{i<=k} e(i) + Kd (e(k) - e(k-1)) / Ts.
// The same triple also holds the PID-type learning gains of eq. (17).
#include <string>

#include "pdilc/base/error.hpp"

namespace pdilc {

// The largest gain a file may give [input units / µm, and per s or times s]: the paper's are ~3.
// Beyond it the PID coefficients (Kd / Ts at Ts = 1 µs: 1e18) and the products with an error
// of up to a km (1e9 µm) stay finite; 1e308 would overflow to inf, far from the line that set it.
constexpr double kMaxPidGain = 1e12;

struct PidGains {
  double kp = 0.0;  // [input units / µm]
  double ki = 0.0;  // [input units / (µm s)]
  double kd = 0.0;  // [input units s / µm]

  void validate(const std::string& where) const {
    require_finite(kp, where + ".kp");
    require_finite(ki, where + ".ki");
    require_finite(kd, where + ".kd");
  }
};

inline bool operator==(const PidGains& a, const PidGains& b) {
  return a.kp == b.kp && a.ki == b.ki && a.kd == b.kd;
}

}  // namespace pdilc
