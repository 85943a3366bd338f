#include "pdilc/analysis/frequency_bound.hpp"

#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/FFT>

#include "pdilc/base/constants.hpp"
#include "pdilc/base/golden_section.hpp"

namespace pdilc {

LtiEquivalent::LtiEquivalent(const LearnedSignalLoop& ss, double r, double pole_radius,
                             std::size_t min_terms)
    : fast_(ss.A, ss.B, ss.C), rational_(std::abs(r - 1.0) <= 1e-6) {
  if (rational_) return;
  // Enough samples for the step response to settle to 1e-13 (capped: very slow loops).
  std::size_t K = 4'000'000;
  if (pole_radius < 1.0 && pole_radius > 0.0)
    K = std::min<std::size_t>(
        K, static_cast<std::size_t>(std::ceil(std::log(1e-13) / std::log(pole_radius))));
  K = std::max<std::size_t>(K, static_cast<std::size_t>(std::ceil((min_terms + 2) * r)) + 2);
  const std::vector<double> h = ss.impulse_response(K + 1);
  std::vector<double> s(K + 1, 0.0);
  for (std::size_t k = 1; k <= K; ++k) s[k] = s[k - 1] + h[k];
  const auto st = [&](double t) {
    if (t <= 0.0) return 0.0;
    const auto k = static_cast<std::size_t>(std::floor(t));
    if (k >= K) return s[K];
    const double f = t - static_cast<double>(k);
    return (1.0 - f) * s[k] + f * s[k + 1];
  };
  const auto ng = static_cast<std::size_t>(std::floor(static_cast<double>(K - 1) / r));
  g_.assign(ng + 1, 0.0);
  for (std::size_t n = 1; n <= ng; ++n)
    g_[n] = st(static_cast<double>(n) * r) - st(static_cast<double>(n - 1) * r);
}

std::complex<double> LtiEquivalent::operator()(double theta) {
  if (rational_) return fast_(theta);
  // Rotation recurrence, re-anchored every 512 terms against rounding drift.
  std::complex<double> acc = 0.0, p = 1.0;
  const std::complex<double> z = std::polar(1.0, -theta);
  for (std::size_t n = 1; n < g_.size(); ++n) {
    p = (n % 512 == 0) ? std::polar(1.0, -theta * static_cast<double>(n)) : p * z;
    acc += g_[n] * p;
  }
  return acc;
}

double LtiEquivalent::markov(std::size_t n, const std::vector<double>& h) const {
  if (rational_) return n < h.size() ? h[n] : 0.0;
  return n < g_.size() ? g_[n] : 0.0;
}

std::vector<std::complex<double>> LtiEquivalent::on_fft_grid(std::size_t L) const {
  std::vector<double> in(L, 0.0);
  for (std::size_t n = 0; n < g_.size() && n < L; ++n) in[n] = g_[n];
  // Terms beyond L fold onto the grid (aliasing of the DTFT samples): add them modulo L.
  for (std::size_t n = L; n < g_.size(); ++n) in[n % L] += g_[n];
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> out;
  fft.fwd(out, in);
  out.resize(L / 2 + 1);
  return out;
}

LawSymbol pd_symbol(double a, double b, int m) {
  return [a, b, m](double theta, std::complex<double>) { return learning_symbol(a, b, m, theta); };
}

double FrequencyData::bound(const std::function<double(double)>& qmag, const LawSymbol& L,
                            std::size_t* arg) const {
  double best = -1.0;
  std::size_t bi = 0;
  for (std::size_t i = 0; i < theta.size(); ++i) {
    const double f = qmag(theta[i]) * std::abs(1.0 - L(theta[i], H[i]) * H[i]);
    if (f > best) best = f, bi = i;
  }
  if (arg) *arg = bi;
  return best;
}

double FrequencyData::hz(double t) const { return t / (2.0 * kPi) * rate_hz; }

FrequencyData frequency_grid(LtiEquivalent& lti, int points, double rate_hz) {
  FrequencyData fd;
  fd.rate_hz = rate_hz;
  // The non-rational case evaluates each logarithmic point by a direct sum over g: fewer points.
  const int nlog = lti.rational() ? std::max(16, points / 2) : std::max(16, points / 16);
  std::vector<std::pair<double, std::complex<double>>> pts;
  if (lti.rational()) {
    for (int i = 0; i <= points; ++i) {
      const double t = kPi * i / points;
      pts.emplace_back(t, lti(t));
    }
  } else {
    std::size_t L = 1;
    while (L < std::max<std::size_t>(4 * lti.terms(), 2 * static_cast<std::size_t>(points)))
      L <<= 1;
    const auto Hf = lti.on_fft_grid(L);
    for (std::size_t k = 0; k < Hf.size(); ++k) pts.emplace_back(2.0 * kPi * k / L, Hf[k]);
  }
  for (int i = 0; i < nlog; ++i) {
    const double t = kPi * std::pow(10.0, -7.0 + 7.0 * i / nlog);
    pts.emplace_back(t, lti(t));
  }
  std::sort(pts.begin(), pts.end(), [](const auto& p, const auto& q) { return p.first < q.first; });
  for (const auto& p : pts) fd.theta.push_back(p.first), fd.H.push_back(p.second);
  return fd;
}

FrequencyPeak frequency_peak(const FrequencyData& fd, LtiEquivalent& lti,
                             const std::function<double(double)>& qmag, const LawSymbol& L) {
  std::size_t arg = 0;
  FrequencyPeak p;
  p.sup = fd.bound(qmag, L, &arg);
  p.theta = fd.theta[arg];
  const double lo = fd.theta[arg > 0 ? arg - 1 : 0];
  const double hi = fd.theta[std::min(arg + 1, fd.theta.size() - 1)];
  const auto f = [&](double t) {
    const std::complex<double> H = lti(t);
    return qmag(t) * std::abs(1.0 - L(t, H) * H);
  };
  const Maximum1d refined = golden_section_max(f, lo, hi);
  if (refined.f > p.sup) p.sup = refined.f, p.theta = refined.x;
  return p;
}

}  // namespace pdilc
