// The Q filter: Butterworth design, the zero-phase operator Q = C F^T F S and its transpose.
//
// How apply() avoids filtering the padding. Write the forward filter F (the cascade of sections,
// transposed direct form II) as a state space s' = A s + B x, y = C s + D x over the sections'
// states (dim = 2 per section). Everything the 2P padding samples contribute is linear in a few
// numbers, with weights that depend only on the filter and P:
//  - the forward state entering the signal: S_0 = sum_{i<P} A^i B x(mirror(-1-i)) (K below);
//  - the backward state entering the signal from the end: the backward pass runs over the
//    forward output in the end padding, which is the free response of the forward state S_n
//    plus the response to the padding's input, so T = M S_n + sum_{m<P} A^m W_0 x(mirror(n+m)),
//    with M = sum_k A^k B C A^k and W_0 = sum_i A^i B f(i).
// So one application costs two passes over the n signal samples plus dot products of length P
// (vectorised), instead of two recursive passes over n + 2P samples; the operator is the same as
// the explicit padding's (apply_padded()) to rounding (tested). apply_transpose() uses the same
// weights for its folds.
#include "pdilc/learning/q_filter.hpp"

#include <algorithm>
#include <cmath>

#include "pdilc/base/constants.hpp"
#include "pdilc/base/error.hpp"

namespace pdilc {
namespace {

// Both passes' start-up transients decay like r^k (r: the slowest pole radius); the padding
// makes them r^P <= kPadDecay before the first real sample.
constexpr double kPadDecay = 1e-15;
// Upper bound on P (a cutoff far below the sampling rate would otherwise ask for millions of
// samples): beyond it the edges keep a residual transient of r^P.
constexpr std::size_t kMaxPad = std::size_t{1} << 22;
// Largest P x dim for which the edge weights are tabulated (4 tables of that many doubles);
// beyond it apply() filters the padding explicitly.
constexpr std::size_t kMaxEdgeTable = std::size_t{1} << 18;

using Sections = std::vector<std::array<double, 5>>;

// One sample through the cascade (transposed direct form II), states w[2 s], w[2 s + 1].
inline double cascade_step(const Sections& sections, double* w, double x) {
  for (std::size_t s = 0; s < sections.size(); ++s) {
    const auto& c = sections[s];
    const double y = c[0] * x + w[2 * s];
    w[2 * s] = c[1] * x - c[3] * y + w[2 * s + 1];
    w[2 * s + 1] = c[2] * x - c[4] * y;
    x = y;
  }
  return x;
}

// Filters z[0..len) through the cascade in place, in the given direction, starting from the
// states `w` (updated to the final states). One sweep per section (the sections' recursions are
// serial chains; sweeping each over the whole signal keeps its coefficients in registers).
void sweep(const Sections& sections, double* w, double* z, std::size_t len, bool backward) {
  for (std::size_t s = 0; s < sections.size(); ++s) {
    const double b0 = sections[s][0], b1 = sections[s][1], b2 = sections[s][2], a1 = sections[s][3],
                 a2 = sections[s][4];
    double w1 = w[2 * s], w2 = w[2 * s + 1];
    for (std::size_t i = 0; i < len; ++i) {
      const std::size_t k = backward ? len - 1 - i : i;
      const double x = z[k];
      const double y = b0 * x + w1;
      w1 = b1 * x - a1 * y + w2;
      w2 = b2 * x - a2 * y;
      z[k] = y;
    }
    w[2 * s] = w1, w[2 * s + 1] = w2;
  }
}

}  // namespace

// The padding's weights (all dim-major: row d holds P numbers).
struct QFilter::Edges {
  std::size_t dim = 0, pad = 0;
  std::vector<double> K;  // K[d][i]: state d after an impulse i + 1 samples earlier (A^i B)
  std::vector<double> W;  // W[d][m]: A^m W_0, backward state per end-padding input x(n+m)
  std::vector<double> M;  // M[d][e]: backward state d per unit forward state e at the end
  std::vector<double> O;  // O[d][k]: output k samples after a unit state d, no input (C A^k)
  std::vector<double> R;  // R[d][k]: backward output at n + k per unit forward state d at n
  // For signals of exactly `folded` samples (0: none): K, W, O, R summed onto the sample each
  // padding position mirrors, dim x folded each, so that the mirror index is never evaluated.
  std::size_t folded = 0;
  std::vector<double> Kf, Wf, Of, Rf;
};

std::shared_ptr<const QFilter::Edges> QFilter::make_edges(const Sections& sections, std::size_t P,
                                                          std::size_t length) {
  auto e = std::make_shared<Edges>();
  const std::size_t dim = 2 * sections.size();
  e->dim = dim, e->pad = P;
  e->K.assign(dim * P, 0.0), e->W.assign(dim * P, 0.0), e->M.assign(dim * dim, 0.0);
  e->O.assign(dim * P, 0.0), e->R.assign(dim * P, 0.0);
  std::vector<double> w(dim, 0.0), f(P);
  for (std::size_t i = 0; i < P; ++i) {  // impulse response f and its states K
    f[i] = cascade_step(sections, w.data(), i == 0 ? 1.0 : 0.0);
    for (std::size_t d = 0; d < dim; ++d) e->K[d * P + i] = w[d];
  }
  std::vector<double> w0(dim, 0.0);  // W_0 = sum_i A^i B f(i); K[:, i] = A^i B
  for (std::size_t d = 0; d < dim; ++d)
    for (std::size_t i = 0; i < P; ++i) w0[d] += e->K[d * P + i] * f[i];
  w = w0;
  for (std::size_t m = 0; m < P; ++m) {  // W_m = A^m W_0: free steps from W_0
    for (std::size_t d = 0; d < dim; ++d) e->W[d * P + m] = w[d];
    if (m + 1 < P) {
      // A w: one step without input, the output discarded.
      cascade_step(sections, w.data(), 0.0);
    }
  }
  std::vector<double> yfree(P), back(dim);
  for (std::size_t u = 0; u < dim; ++u) {  // per unit forward state: O, then R and M
    std::fill(w.begin(), w.end(), 0.0);
    w[u] = 1.0;
    for (std::size_t k = 0; k < P; ++k)
      yfree[k] = e->O[u * P + k] = cascade_step(sections, w.data(), 0.0);
    std::fill(back.begin(), back.end(), 0.0);
    for (std::size_t k = P; k-- > 0;)
      e->R[u * P + k] = cascade_step(sections, back.data(), yfree[k]);
    for (std::size_t d = 0; d < dim; ++d) e->M[d * dim + u] = back[d];
  }
  if (length > 0 && P > length) {
    const std::size_t n = length;
    e->folded = n;
    e->Kf.assign(dim * n, 0.0), e->Wf.assign(dim * n, 0.0);
    e->Of.assign(dim * n, 0.0), e->Rf.assign(dim * n, 0.0);
    for (std::size_t i = 0; i < P; ++i) {
      const std::size_t front = mirror_index(-1 - static_cast<std::ptrdiff_t>(i), n);
      const std::size_t back_i = mirror_index(static_cast<std::ptrdiff_t>(n + i), n);
      for (std::size_t d = 0; d < dim; ++d) {
        e->Kf[d * n + front] += e->K[d * P + i];
        e->Of[d * n + front] += e->O[d * P + i];
        e->Wf[d * n + back_i] += e->W[d * P + i];
        e->Rf[d * n + back_i] += e->R[d * P + i];
      }
    }
  }
  return e;
}

QFilter::QFilter(const QFilterSpec& spec, double fs, std::size_t length)
    : spec_(spec), sample_rate_hz_(fs) {
  spec.validate(fs);
  if (spec.kind != QFilterSpec::Kind::lowpass) return;
  // Bilinear transform s = 2 fs (1 - z^-1)/(1 + z^-1) with the analog cutoff prewarped to
  // Omega_c = 2 fs tan(pi fc / fs), so the digital filter is -3 dB exactly at fc. With
  // W = Omega_c / (2 fs) = tan(pi fc / fs), a prototype section Omega_c^2 / (s^2 + 2 zeta
  // Omega_c s + Omega_c^2), 2 zeta = 2 sin(pi (2k+1) / (2n)), becomes
  //   W^2 (1 + z^-1)^2 / ((1 + 2 zeta W + W^2) + 2 (W^2 - 1) z^-1 + (1 - 2 zeta W + W^2) z^-2).
  const int n = spec.order;
  const double W = std::tan(kPi * spec.cutoff_hz / fs);
  double r_max = 0.0;
  for (int k = 0; k < n / 2; ++k) {
    const double two_zeta = 2.0 * std::sin(kPi * (2.0 * k + 1.0) / (2.0 * n));
    const double a0 = 1.0 + two_zeta * W + W * W;
    const double b0 = W * W / a0;
    const double a1 = 2.0 * (W * W - 1.0) / a0;
    const double a2 = (1.0 - two_zeta * W + W * W) / a0;
    sections_.push_back({b0, 2.0 * b0, b0, a1, a2});
    // Complex pair: |p|^2 = a2; a real pair (never for Butterworth, but safe): the larger root.
    const double disc = a1 * a1 - 4.0 * a2;
    const double r =
        disc < 0.0
            ? std::sqrt(a2)
            : std::max(std::abs(-a1 + std::sqrt(disc)), std::abs(-a1 - std::sqrt(disc))) / 2.0;
    r_max = std::max(r_max, r);
  }
  if (n % 2 == 1) {
    // Omega_c / (s + Omega_c) -> W (1 + z^-1) / ((1 + W) + (W - 1) z^-1).
    const double b0 = W / (1.0 + W);
    const double a1 = (W - 1.0) / (1.0 + W);
    sections_.push_back({b0, b0, 0.0, a1, 0.0});
    r_max = std::max(r_max, std::abs(a1));
  }
  if (r_max <= 0.0) {
    pad_ = 8;
  } else {
    const double p = std::ceil(std::log(kPadDecay) / std::log(r_max));
    pad_ = std::min<std::size_t>(kMaxPad, static_cast<std::size_t>(std::max(8.0, p)));
  }
  if (pad_ * 2 * sections_.size() <= kMaxEdgeTable) edges_ = make_edges(sections_, pad_, length);
}

double QFilter::dc_gain() const {
  return spec_.kind == QFilterSpec::Kind::identity ? 1.0 : spec_.forgetting;
}

void QFilter::scale_lowpass(double* out, std::size_t n) const {
  const double q = spec_.forgetting;
  if (q != 1.0)
    for (std::size_t i = 0; i < n; ++i) out[i] *= q;
}

double QFilter::scalar() const {
  require(is_scalar(), "QFilter::scalar: ", spec_.to_string(), " is not a scalar filter");
  return spec_.kind == QFilterSpec::Kind::identity ? 1.0 : spec_.forgetting;
}

std::size_t QFilter::mirror_index(std::ptrdiff_t p, std::size_t n) {
  // Half-sample symmetric (mirror) extension, period 2n: x(-1-k) = x(k), x(n+k) = x(n-1-k).
  const auto period = static_cast<std::ptrdiff_t>(2 * n);
  std::ptrdiff_t r = p % period;
  if (r < 0) r += period;
  return static_cast<std::size_t>(r < static_cast<std::ptrdiff_t>(n) ? r : period - 1 - r);
}

bool QFilter::scalar_apply(const double* in, std::size_t n, double* out) const {
  require(n >= 1, "Q filter: expected a signal of at least 1 sample");
  switch (spec_.kind) {
    case QFilterSpec::Kind::identity:
      if (in != out) std::copy(in, in + n, out);
      return true;
    case QFilterSpec::Kind::forgetting:
      for (std::size_t i = 0; i < n; ++i) out[i] = spec_.forgetting * in[i];
      return true;
    case QFilterSpec::Kind::lowpass:
      break;
  }
  return false;
}

void QFilter::apply(const double* in, std::size_t n, double* out) const {
  if (scalar_apply(in, n, out)) return;
  if (!edges_) return apply_padded(in, n, out);
  const Edges& E = *edges_;
  const std::size_t P = E.pad, dim = E.dim;
  double s0[16] = {0.0}, t[16] = {0.0};
  for (std::size_t d = 0; d < dim; ++d) {
    double a = 0.0, b = 0.0;
    if (n == E.folded) {
      const double* K = &E.Kf[d * n];
      const double* W = &E.Wf[d * n];
      for (std::size_t j = 0; j < n; ++j) a += K[j] * in[j], b += W[j] * in[j];
    } else if (P <= n) {
      const double* K = &E.K[d * P];
      const double* W = &E.W[d * P];
      for (std::size_t i = 0; i < P; ++i) a += K[i] * in[i];          // x(-1-i) = x(i)
      for (std::size_t m = 0; m < P; ++m) b += W[m] * in[n - 1 - m];  // x(n+m) = x(n-1-m)
    } else {  // the mirror image wraps around: index it explicitly
      const double* K = &E.K[d * P];
      const double* W = &E.W[d * P];
      for (std::size_t i = 0; i < P; ++i)
        a += K[i] * in[mirror_index(-1 - static_cast<std::ptrdiff_t>(i), n)];
      for (std::size_t m = 0; m < P; ++m)
        b += W[m] * in[mirror_index(static_cast<std::ptrdiff_t>(n + m), n)];
    }
    s0[d] = a, t[d] = b;
  }
  if (in != out) std::copy(in, in + n, out);
  sweep(sections_, s0, out, n, false);   // F, from the state the front padding leaves
  for (std::size_t d = 0; d < dim; ++d)  // T = M S_n + (the end padding's input)
    for (std::size_t u = 0; u < dim; ++u) t[d] += E.M[d * dim + u] * s0[u];
  sweep(sections_, t, out, n, true);  // F^T, from the state the end padding leaves
  scale_lowpass(out, n);
}

void QFilter::apply_transpose(const double* in, std::size_t n, double* out) const {
  if (scalar_apply(in, n, out)) return;  // symmetric
  if (!edges_) return apply_transpose_padded(in, n, out);
  // Q^T = S^T F^T F C^T: the padding's input is zero, so the forward pass starts from zero
  // state; the backward pass enters from the end with M S_n; the backward outputs in both pads
  // (R S_n at the end, the free response O T_0 of the backward state at the front) fold back
  // onto the samples they mirror.
  const Edges& E = *edges_;
  const std::size_t P = E.pad, dim = E.dim;
  double sn[16] = {0.0}, t[16] = {0.0};
  if (in != out) std::copy(in, in + n, out);
  sweep(sections_, sn, out, n, false);
  for (std::size_t d = 0; d < dim; ++d)
    for (std::size_t u = 0; u < dim; ++u) t[d] += E.M[d * dim + u] * sn[u];
  sweep(sections_, t, out, n, true);  // t: the backward state after sample 0
  for (std::size_t d = 0; d < dim; ++d) {
    const double* R = &E.R[d * P];
    const double* O = &E.O[d * P];
    const double a = sn[d], b = t[d];
    if (n == E.folded) {
      const double* Rf = &E.Rf[d * n];
      const double* Of = &E.Of[d * n];
      for (std::size_t j = 0; j < n; ++j) out[j] += Rf[j] * a + Of[j] * b;
    } else if (P <= n) {
      for (std::size_t k = 0; k < P; ++k) out[n - 1 - k] += R[k] * a;  // x(n+k) mirrors x(n-1-k)
      for (std::size_t i = 0; i < P; ++i) out[i] += O[i] * b;          // x(-1-i) mirrors x(i)
    } else {
      for (std::size_t k = 0; k < P; ++k)
        out[mirror_index(static_cast<std::ptrdiff_t>(n + k), n)] += R[k] * a;
      for (std::size_t i = 0; i < P; ++i)
        out[mirror_index(-1 - static_cast<std::ptrdiff_t>(i), n)] += O[i] * b;
    }
  }
  scale_lowpass(out, n);
}

void QFilter::apply_padded(const double* in, std::size_t n, double* out) const {
  if (scalar_apply(in, n, out)) return;
  std::vector<double> z;
  const std::size_t P = pad_, len = n + 2 * P;
  z.resize(len);
  const auto sP = static_cast<std::ptrdiff_t>(P);
  for (std::size_t k = 0; k < P; ++k) {  // S: mirror extension
    z[k] = in[mirror_index(static_cast<std::ptrdiff_t>(k) - sP, n)];
    z[P + n + k] = in[mirror_index(static_cast<std::ptrdiff_t>(n + k), n)];
  }
  std::copy(in, in + n, z.begin() + P);
  double w[16] = {0.0};
  sweep(sections_, w, z.data(), len, false);  // F
  std::fill(w, w + 16, 0.0);
  sweep(sections_, w, z.data(), len, true);          // F^T
  std::copy(z.begin() + P, z.begin() + P + n, out);  // C: crop
  scale_lowpass(out, n);
}

void QFilter::apply_transpose_padded(const double* in, std::size_t n, double* out) const {
  if (scalar_apply(in, n, out)) return;
  std::vector<double> z;
  const std::size_t P = pad_, len = n + 2 * P;
  z.assign(len, 0.0);
  std::copy(in, in + n, z.begin() + P);  // C^T: zero padding
  double w[16] = {0.0};
  sweep(sections_, w, z.data(), len, false);  // F (Q^T = S^T F^T F C^T)
  std::fill(w, w + 16, 0.0);
  sweep(sections_, w, z.data(), len, true);          // F^T
  std::copy(z.begin() + P, z.begin() + P + n, out);  // S^T: fold each pad sample back
  const auto sP = static_cast<std::ptrdiff_t>(P);    // onto the sample it mirrors
  for (std::size_t k = 0; k < P; ++k) {
    out[mirror_index(static_cast<std::ptrdiff_t>(k) - sP, n)] += z[k];
    out[mirror_index(static_cast<std::ptrdiff_t>(n + k), n)] += z[P + n + k];
  }
  scale_lowpass(out, n);
}

std::complex<double> QFilter::response(double omega) const {
  switch (spec_.kind) {
    case QFilterSpec::Kind::identity:
      return 1.0;
    case QFilterSpec::Kind::forgetting:
      return spec_.forgetting;
    case QFilterSpec::Kind::lowpass:
      break;
  }
  // q |F(e^{j omega})|^2, the response of the forward-backward pair (zero phase).
  const std::complex<double> zi = std::polar(1.0, -omega);  // z^-1
  double mag2 = spec_.forgetting;
  for (const auto& s : sections_) {
    const std::complex<double> num = s[0] + zi * (s[1] + zi * s[2]);
    const std::complex<double> den = 1.0 + zi * (s[3] + zi * s[4]);
    mag2 *= std::norm(num) / std::norm(den);
  }
  return mag2;
}

std::vector<double> QFilter::forward_impulse_response(std::size_t length) const {
  std::vector<double> f(length, 0.0);
  if (length == 0) return f;
  f[0] = 1.0;
  if (spec_.kind == QFilterSpec::Kind::lowpass) {
    double w[16] = {0.0};
    sweep(sections_, w, f.data(), length, false);
  } else if (spec_.kind == QFilterSpec::Kind::forgetting) {
    f[0] = spec_.forgetting;
  }
  return f;
}

}  // namespace pdilc
