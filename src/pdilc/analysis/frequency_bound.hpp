#pragma once
// The frequency-domain bound of one axis' learning iteration (docs/convergence.md, section 4):
// sup_theta |Q(e^{j theta}) (1 - L(e^{j theta}) H(e^{j theta}))|, L(z) = a z^m + b z^(m-1), with
// H the learning grid's LTI equivalent of Psi P_N Phi. For TDILC (and PDILC with one sample per
// grid step at the nominal master speed) H is the closed loop from learned signal to output
// itself; otherwise the sampled step-response sequence below.
#include <complex>
#include <functional>
#include <vector>

#include "pdilc/sim/closed_loop.hpp"
#include "pdilc/sim/frequency_response.hpp"

namespace pdilc {

// L(e^{j theta}) = a e^{j m theta} + b e^{j (m-1) theta}: the learning law's symbol (eq. (20)).
inline std::complex<double> learning_symbol(double a, double b, int m, double theta) {
  return a * std::polar(1.0, m * theta) + b * std::polar(1.0, (m - 1) * theta);
}

// A learning law's symbol L(e^{j theta}) given the loop's H(e^{j theta}) (the model-based laws'
// symbols are functions of H: ModelLaw::symbol).
using LawSymbol = std::function<std::complex<double>(double theta, std::complex<double> H)>;
LawSymbol pd_symbol(double a, double b, int m);  // learning_symbol(a, b, m, theta)

// The learning grid's LTI equivalent of Psi P_N Phi: TDILC, or PDILC with r = dx / (V Ts) = 1
// samples per grid step: H itself (exact rational). Otherwise the sequence
// g(n) = s(n r) - s((n - 1) r), s the step response of H linearly interpolated between samples:
// a constant master speed V, cells of r samples and crossings every r samples (exact for integer
// r, the constant-speed part of the trial).
class LtiEquivalent {
 public:
  // pole_radius: the loop's largest |pole| (how long the step response takes to settle);
  // min_terms: at least this many terms of g.
  LtiEquivalent(const LearnedSignalLoop& loop, double r, double pole_radius, std::size_t min_terms);
  bool rational() const { return rational_; }
  std::complex<double> operator()(double theta);  // [rad per grid step]
  // g(n) (PDILC with r != 1), or h(n) taken from `h`.
  double markov(std::size_t n, const std::vector<double>& h) const;
  // H on the grid theta_k = 2 pi k / L, k = 0..L/2 (FFT of g), for the non-rational case.
  std::vector<std::complex<double>> on_fft_grid(std::size_t L) const;
  std::size_t terms() const { return g_.size(); }

 private:
  FrequencyResponse fast_;
  bool rational_;
  std::vector<double> g_;
};

// H on a frequency grid, and the bound for any (Q, a, b, m) on it.
struct FrequencyData {
  std::vector<double> theta;            // [rad per grid step], sorted
  std::vector<std::complex<double>> H;  // the LTI equivalent on the grid
  double rate_hz = 1.0;                 // grid steps per second (1/Ts, or V/dx for PDILC)

  // max over the grid of |Q(theta)| |1 - L H|; `arg` receives the grid index of the maximum.
  double bound(const std::function<double(double)>& qmag, const LawSymbol& L,
               std::size_t* arg = nullptr) const;
  double bound(const std::function<double(double)>& qmag, double a, double b, int m,
               std::size_t* arg = nullptr) const {
    return bound(qmag, pd_symbol(a, b, m), arg);
  }
  double hz(double theta) const;  // theta [rad per grid step] in Hz
};

// `points` linearly spaced frequencies on [0, pi] (or the FFT grid), plus a logarithmic grid down
// to 1e-7 pi, where the bound usually peaks (integral action, slow loops).
FrequencyData frequency_grid(LtiEquivalent& lti, int points, double rate_hz);

struct FrequencyPeak {
  double sup = 0.0;    // the bound
  double theta = 0.0;  // where [rad per grid step]
};
// The bound's grid maximum refined by golden section between its neighbouring grid points.
FrequencyPeak frequency_peak(const FrequencyData& fd, LtiEquivalent& lti,
                             const std::function<double(double)>& qmag, const LawSymbol& L);
inline FrequencyPeak frequency_peak(const FrequencyData& fd, LtiEquivalent& lti,
                                    const std::function<double(double)>& qmag, double a, double b,
                                    int m) {
  return frequency_peak(fd, lti, qmag, pd_symbol(a, b, m));
}

}  // namespace pdilc
