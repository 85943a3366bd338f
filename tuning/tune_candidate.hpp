#pragma once
// One point of the tuner's search: every gain and learning setting that `pdilc tune` may change.
#include <optional>
#include <string>

#include "pdilc/learning/learning_setup.hpp"
#include "pdilc/learning/q_filter.hpp"
#include "pdilc/plants/pid.hpp"
#include "pdilc/sim/architecture.hpp"

namespace pdilc {

struct TuneCandidate {
  PidGains feedback[2];  // feedback PID per axis (x, y)
  PidGains learning[2];  // PID-type learning gains per axis (eq. (17))
  // CCILC: the contour learning gains (eq. (C3)); unset: the mean of the axes' gains.
  std::optional<PidGains> contour;
  Architecture architecture = Architecture::parallel;
  int lead = 1;                 // m
  double q_forgetting = 1.0;    // Q = forgetting * (low-pass or identity)
  double q_cutoff_hz = 0.0;     // 0: no low-pass
  int q_order = 2;              // Butterworth order of the low-pass
  std::optional<double> dx_um;  // PDILC Δx (default: the master's largest travel per sample)

  // The Q filter these settings describe: identity, forgetting, low-pass, or both (the
  // low-pass scaled by the forgetting factor).
  QFilterSpec q_spec() const;
  std::string describe() const;
};

}  // namespace pdilc
