#include "pdilc/analysis/noise_response.hpp"

#include <cmath>
#include <complex>

#include "pdilc/analysis/frequency_bound.hpp"
#include "pdilc/analysis/sensitivity.hpp"
#include "pdilc/base/constants.hpp"
#include "pdilc/base/error.hpp"

namespace pdilc {

double effective_noise_um(const Measurement& m) {
  return std::sqrt(m.noise_um * m.noise_um + m.quantization_um * m.quantization_um / 12.0);
}

NoiseResponse noise_response(const AxisLoop& loop, const LearningSetup& setup, int axis,
                             double sigma_um, int points) {
  require(axis == 0 || axis == 1, "noise_response: axis ", axis, ": expected 0 or 1");
  require(points >= 16, "noise_response: points = ", points, ": expected >= 16");
  NoiseResponse r;
  r.sigma_um = sigma_um;
  if (!(sigma_um > 0.0)) return r;
  const LearnedSignalLoop hl = learned_signal_loop(loop, setup.architecture);
  FrequencyResponse H(hl.A, hl.B, hl.C);
  const LearningCoefficients& c = setup.coeffs[axis];
  // The grid's frequency per time sample: 1 for TDILC and PDILC on the sample grid; a uniform
  // position grid at the nominal master speed otherwise (its constant-speed part).
  const double grid_per_sample = setup.grid_rate_hz() * setup.ts_s;
  const bool learns = setup.controller != ControllerKind::fb;
  double fb = 0.0, ln = 0.0;
  for (int i = 0; i < points; ++i) {
    const double w = (i + 0.5) * kPi / points;  // [rad/sample]
    const std::complex<double> G = plant_response(loop, w);
    const std::complex<double> S = 1.0 / (1.0 + G * pid_response(loop, w));
    const std::complex<double> T = 1.0 - S;
    fb += std::norm(T);
    if (!learns) continue;
    const double theta = w / grid_per_sample;  // [rad per grid step]
    if (theta >= kPi) continue;  // above the grid's Nyquist frequency the grid does not learn
    const std::complex<double> h = H(w);
    const std::complex<double> L = learning_symbol(c.a, c.b, setup.lead, theta);
    const std::complex<double> q = setup.q.response(theta);
    const double g2 = std::norm(q * (1.0 - L * h));
    const double num = std::norm(h) * std::norm(q * L * S);
    if (g2 >= 1.0) {
      // 0/0 at DC where integral action makes S = H = 0; anything else cannot settle.
      if (num > 1e-300) r.bounded = false;
      continue;
    }
    ln += num / (1.0 - g2);
  }
  const double s2 = sigma_um * sigma_um;
  r.feedback_um2 = s2 * fb / points;
  r.learning_um2 = s2 * ln / points;
  return r;
}

ContourNoiseWeights contour_noise_weights(const Trajectory& tr) {
  const std::size_t n = tr.size();
  ContourNoiseWeights w;
  if (n < 2) return w;
  std::vector<double> tx(n, 0.0), ty(n, 0.0);
  std::vector<bool> moving(n, false);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t a = k > 0 ? k - 1 : 0, b = k + 1 < n ? k + 1 : n - 1;
    const double dx = tr.x[b] - tr.x[a], dy = tr.y[b] - tr.y[a];
    const double len = std::hypot(dx, dy);
    if (len > 1e-12) tx[k] = dx / len, ty[k] = dy / len, moving[k] = true;
  }
  // Rests take the direction of the nearest moving sample (forward, then backward, fill).
  bool any = false;
  for (std::size_t k = 0; k < n; ++k)
    if (moving[k])
      any = true;
    else if (k > 0 && (moving[k - 1] || any))
      tx[k] = tx[k - 1], ty[k] = ty[k - 1], moving[k] = true;
  if (!any) return w;
  for (std::size_t k = n; k-- > 0;)
    if (!moving[k] && k + 1 < n) tx[k] = tx[k + 1], ty[k] = ty[k + 1];
  double sx = 0.0, sy = 0.0;
  for (std::size_t k = 0; k < n; ++k) sx += ty[k] * ty[k], sy += tx[k] * tx[k];
  w.wx = sx / static_cast<double>(n);
  w.wy = sy / static_cast<double>(n);
  return w;
}

}  // namespace pdilc
