#pragma once
// The Q filter of the learning update (eqs. (2), (16), (20)): identity, a constant forgetting
// factor, or a zero-phase Butterworth low-pass (forward-backward filtering). The convergence
// analysis uses exactly the operator apply() applies, and its transpose.
#include <array>
#include <complex>
#include <string>
#include <vector>

namespace pdilc {

struct QFilterSpec {
  enum class Kind { identity, forgetting, lowpass };
  Kind kind = Kind::identity;
  double forgetting = 1.0;  // Q = forgetting * I, in (0, 1]
  int order = 2;            // Butterworth order (lowpass), 1..8
  double cutoff_hz = 0.0;   // -6 dB cutoff of the zero-phase pair [Hz]; for PDILC: Hz at the
                            // nominal (cruise) master speed
  // "none" | "forget:F" | "lowpass:ORDER:HZ"; throws naming the option on bad text.
  static QFilterSpec parse(const std::string& text);
  std::string to_string() const;  // inverse of parse
  // Throws unless the parameters are valid for a signal sampled at sample_rate_hz (cutoff
  // strictly below Nyquist = sample_rate_hz / 2).
  void validate(double sample_rate_hz) const;
};

// A designed Q filter for one sampling rate. Immutable; apply() is thread-safe.
class QFilter {
 public:
  QFilter() = default;  // identity
  QFilter(const QFilterSpec& spec, double sample_rate_hz);

  // out = Q in, for a signal of n samples (in == out allowed).
  void apply(const double* in, std::size_t n, double* out) const;
  // out = Q^T in (the adjoint, for the 2-norm of the lifted iteration).
  void apply_transpose(const double* in, std::size_t n, double* out) const;
  // Q(e^{j omega}) as it enters the frequency-domain convergence bound; for the zero-phase
  // low-pass this is |F(e^{j omega})|^2 (real, >= 0). omega in rad/sample.
  std::complex<double> response(double omega) const;

  bool is_identity() const { return spec_.kind == QFilterSpec::Kind::identity; }
  // Identity or forgetting factor: Q = q I, causal and diagonal (the lifted matrix stays
  // triangular).
  bool is_scalar() const { return spec_.kind != QFilterSpec::Kind::lowpass; }
  double scalar() const;  // q of a scalar filter
  const QFilterSpec& spec() const { return spec_; }

 private:
  QFilterSpec spec_;
  double sample_rate_hz_ = 1.0;
  // Butterworth as second-order sections: each row b0 b1 b2 a1 a2 (a0 = 1).
  std::vector<std::array<double, 5>> sections_;
  std::size_t pad_ = 0;  // samples of constant extension at each end (edge handling)
};

}  // namespace pdilc
