#pragma once
// The Q filter of the learning update (eqs. (2), (16), (20)): identity, a constant forgetting
// factor, or a zero-phase Butterworth low-pass (forward-backward filtering) scaled by a
// forgetting factor q, its DC gain. The convergence analysis uses exactly the operator apply()
// applies, and its transpose (docs/convergence.md).
//
// Zero-phase low-pass, exactly (n samples in, n samples out; P = edge_padding()):
//   Q = q C F^T F S
//   q:              the DC gain, in (0, 1] (1: the low-pass alone). Why q < 1 with a low-pass:
//                   with integral action in the feedback |1 - L H| = 1 at 0 Hz, so a Q of unit
//                   DC gain makes the iteration's 2-norm tend to 1 as the trial grows; q caps it
//   S: (n+2P) x n   mirror (half-sample symmetric) extension by P samples at each end:
//                   x(-1-k) = x(k), x(n+k) = x(n-1-k), repeated with period 2n when P > n
//   F: (n+2P)^2     lower-triangular Toeplitz matrix of the causal Butterworth filter's impulse
//                   response f (zero initial state): the forward pass
//   F^T = J F J     the backward pass (time-reverse, filter from zero state, time-reverse)
//   C: n x (n+2P)   crop: keep samples P .. P+n-1
// so Q^T = S^T F^T F C^T: zero-pad, forward pass, backward pass, then fold each pad sample back
// onto the sample it mirrors (apply_transpose()).
// Why the mirror extension (edge transients at both ends of a trial are a classic source of
// learned garbage): P is chosen from the slowest pole radius r so that r^P <= 1e-15, so both
// passes' start-up transients (from zero state) die out inside the padding. Then Q equals, to
// ~1e-15, the zero-phase kernel q = f * f(-.) applied to the 2n-periodic even extension of the
// signal, which the DCT-II basis cos(pi k (i + 1/2) / n) diagonalises: Q is symmetric with
// eigenvalues |F(e^{j pi k/n})|^2 in [0, 1]. So a constant passes unchanged (the reference is at
// rest at both ends of a trial, so the learned signal is naturally constant there: no edge
// garbage), and ||Q||_2 <= 1. A constant extension (scipy's filtfilt(padtype='constant')) also
// passes constants, but copies the end sample P times: ||Q||_2 then exceeds 1 (1.27 for
// lowpass:2:20 at 1 kHz), which would show up as a spurious non-monotonic 2-norm of the learning
// iteration. Zero initial states without padding (Q = F^T F exactly) pull both ends towards zero.
#include <array>
#include <complex>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace pdilc {

struct QFilterSpec {
  enum class Kind { identity, forgetting, lowpass };
  Kind kind = Kind::identity;
  // Q = forgetting * I, or forgetting * (the low-pass): in (0, 1], Q's gain at 0 Hz.
  double forgetting = 1.0;
  int order = 2;  // Butterworth order (lowpass), 1..8
  // Cutoff [Hz]: the -3 dB point of the forward (causal) Butterworth filter F, so the zero-phase
  // pair Q = F^T F, |Q| = |F|^2, is -6 dB (|Q| = 1/2) there. For PDILC: Hz at the nominal
  // (cruise) master speed, i.e. the grid is sampled at V/dx nodes per second.
  double cutoff_hz = 0.0;
  // "none" | "forget:F" | "lowpass:ORDER:HZ[:F]" (F: the low-pass's DC gain, 1 when left out);
  // throws naming the option on bad text.
  static QFilterSpec parse(const std::string& text);
  std::string to_string() const;  // inverse of parse
  // Throws unless the parameters are valid for a signal sampled at sample_rate_hz: forgetting in
  // (0, 1] (also with a low-pass), order 1..8, 0 < cutoff < Nyquist = sample_rate_hz / 2.
  void validate(double sample_rate_hz) const;
};

// A designed Q filter for one sampling rate. Immutable; apply() is thread-safe.
class QFilter {
 public:
  QFilter() = default;  // identity
  // Validates spec at sample_rate_hz (throws pdilc::Error) and designs the filter: the analog
  // Butterworth prototype mapped by the bilinear transform with prewarping
  // (Omega_c = 2 fs tan(pi fc / fs)), as second-order sections plus one first-order section for
  // odd orders. `length`: the signal length the filter will mostly see (0: none); where the
  // padding is longer than it (P > length: the mirror image wraps around), the padding's weights
  // are folded onto the signal's samples once, so that an application of that length costs
  // O(length). Any length works either way.
  QFilter(const QFilterSpec& spec, double sample_rate_hz, std::size_t length = 0);

  // out = Q in, for a signal of n >= 1 samples (in == out allowed).
  void apply(const double* in, std::size_t n, double* out) const;
  // out = Q^T in (the exact adjoint, for the 2-norm of the lifted iteration; in == out allowed).
  void apply_transpose(const double* in, std::size_t n, double* out) const;
  // The same two operators by filtering the explicit padding (2 passes over n + 2P samples):
  // the reference that apply() and apply_transpose() equal to rounding; also what they do when
  // P is too long to tabulate the padding's weights.
  void apply_padded(const double* in, std::size_t n, double* out) const;
  void apply_transpose_padded(const double* in, std::size_t n, double* out) const;
  // Q(e^{j omega}) as it enters the frequency-domain convergence bound; for the zero-phase
  // low-pass this is q |F(e^{j omega})|^2 (real, >= 0; q at 0 Hz). omega in rad/sample.
  std::complex<double> response(double omega) const;

  bool is_identity() const { return spec_.kind == QFilterSpec::Kind::identity; }
  // Identity or forgetting factor: Q = q I, causal and diagonal (the lifted matrix stays
  // triangular).
  bool is_scalar() const { return spec_.kind != QFilterSpec::Kind::lowpass; }
  double scalar() const;   // q of a scalar filter; throws for the low-pass
  double dc_gain() const;  // q: Q's gain at 0 Hz (1 for the identity)
  const QFilterSpec& spec() const { return spec_; }
  double sample_rate_hz() const { return sample_rate_hz_; }

  // Low-pass internals, for tests and the documentation of the operator above.
  // Each section b0 b1 b2 a1 a2 (a0 = 1): (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2).
  const std::vector<std::array<double, 5>>& sections() const { return sections_; }
  std::size_t edge_padding() const { return pad_; }  // P (0 unless low-pass)
  // First `length` samples of the causal low-pass's impulse response f (the first column of F,
  // without q: Q = q C F^T F S); for a scalar Q: q at sample 0.
  std::vector<double> forward_impulse_response(std::size_t length) const;
  // Index of the signal sample (0..n-1) that extended position p mirrors (the matrix S).
  static std::size_t mirror_index(std::ptrdiff_t p, std::size_t n);

 private:
  QFilterSpec spec_;
  double sample_rate_hz_ = 1.0;
  // Butterworth as second-order sections: each row b0 b1 b2 a1 a2 (a0 = 1); the first-order
  // section of an odd order has b2 = a2 = 0.
  std::vector<std::array<double, 5>> sections_;
  std::size_t pad_ = 0;  // P: samples of mirror extension at each end (edge handling)
  // The padding's contribution in closed form (q_filter.cpp); shared: a QFilter is copied with
  // every learning setup.
  struct Edges;
  std::shared_ptr<const Edges> edges_;
  static std::shared_ptr<const Edges> make_edges(const std::vector<std::array<double, 5>>& s,
                                                 std::size_t pad, std::size_t length);
  bool scalar_apply(const double* in, std::size_t n, double* out) const;  // false: low-pass
  void scale_lowpass(double* out, std::size_t n) const;                   // out *= q (low-pass)
};

}  // namespace pdilc
