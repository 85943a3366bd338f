#include "pdilc/analysis/sensitivity_gradient.hpp"

#include <cmath>

namespace pdilc {

PidGains sensitivity_peak_gradient(const AxisLoop& loop, const SensitivityPeak& peak) {
  const double w = peak.w_peak, ts = loop.plant.ts_s;
  const std::complex<double> g = plant_response(loop, w);
  const std::complex<double> t = 1.0 + g * pid_response(loop, w);
  const std::complex<double> zi = std::polar(1.0, -w);
  const double t3 = std::pow(std::abs(t), 3);
  const auto d = [&](std::complex<double> dc) { return -std::real(std::conj(t) * g * dc) / t3; };
  return {d(1.0), d(ts / (1.0 - zi)), d((1.0 - zi) / ts)};
}

}  // namespace pdilc
