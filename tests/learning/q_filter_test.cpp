// The Q filter: Butterworth design against the analytic response, zero phase, edge handling,
// the exact adjoint, and the documented matrix construction Q = C F^T F S.
#include "pdilc/learning/q_filter.hpp"

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <random>

#include "pdilc/base/error.hpp"
#include "tests/learning/q_filter_dense.hpp"

using namespace pdilc;
using pdilc::test::dense_of;
using pdilc::test::reflect;

namespace {

constexpr double kPi = 3.14159265358979323846;

QFilter lowpass(int order, double fc, double fs) {
  QFilterSpec s;
  s.kind = QFilterSpec::Kind::lowpass;
  s.order = order;
  s.cutoff_hz = fc;
  return QFilter(s, fs);
}

// |F(e^{jw})|^2 of the prewarped bilinear Butterworth: 1 / (1 + (Omega / Omega_c)^(2n)) with
// Omega = 2 fs tan(w / 2), Omega_c = 2 fs tan(pi fc / fs).
double analytic_mag2(int n, double fc, double fs, double w) {
  const double ratio = std::tan(w / 2.0) / std::tan(kPi * fc / fs);
  return 1.0 / (1.0 + std::pow(ratio, 2.0 * n));
}

}  // namespace

TEST_CASE("Butterworth magnitude matches the analytic prewarped response", "[qfilter]") {
  const double fs = 1000.0;
  for (int n = 1; n <= 8; ++n) {
    for (double fc : {5.0, 50.0, 200.0, 450.0}) {
      const QFilter q = lowpass(n, fc, fs);
      REQUIRE(q.sections().size() == static_cast<std::size_t>((n + 1) / 2));
      // DTFT of the impulse response of the sections actually applied (its tail beyond 3P is
      // below 1e-40 of the peak).
      const std::vector<double> f = q.forward_impulse_response(3 * q.edge_padding() + 64);
      for (double w : {0.0, 0.001, 0.05, 0.3, 2.0 * kPi * fc / fs, 1.0, 2.5, 3.1}) {
        std::complex<double> F = 0.0;
        for (std::size_t k = 0; k < f.size(); ++k) F += f[k] * std::polar(1.0, -w * k);
        const double expected = analytic_mag2(n, fc, fs, w);
        INFO("order " << n << " fc " << fc << " w " << w);
        REQUIRE(std::norm(F) == Approx(expected).margin(1e-12).epsilon(1e-10));
        REQUIRE(q.response(w).real() == Approx(expected).margin(1e-12).epsilon(1e-10));
        REQUIRE(q.response(w).imag() == 0.0);
      }
      // The cutoff is the forward filter's -3 dB point: the zero-phase pair is -6 dB there.
      REQUIRE(q.response(2.0 * kPi * fc / fs).real() == Approx(0.5).epsilon(1e-12));
    }
  }
}

TEST_CASE("A passband sinusoid passes with gain |F|^2 and zero phase", "[qfilter]") {
  const double fs = 1000.0, f0 = 10.0, w = 2.0 * kPi * f0 / fs;
  const QFilter q = lowpass(2, 50.0, fs);
  const std::size_t n = 4000, P = q.edge_padding();
  REQUIRE(2 * P < n);
  std::vector<double> x(n), y(n);
  for (std::size_t k = 0; k < n; ++k) x[k] = std::sin(w * k + 0.3);
  q.apply(x.data(), n, y.data());
  const double g = analytic_mag2(2, 50.0, fs, w);
  REQUIRE(g < 1.0);
  REQUIRE(g > 0.99);
  // Away from the edges (where the mirror image of a sinusoid has a kink) the output is the
  // input scaled by |F|^2, with no delay.
  double worst = 0.0;
  for (std::size_t k = P; k < n - P; ++k) worst = std::max(worst, std::abs(y[k] - g * x[k]));
  REQUIRE(worst < 1e-10);
}

TEST_CASE("A constant passes unchanged, edges included", "[qfilter]") {
  for (auto [order, fc] :
       {std::pair{1, 3.0}, std::pair{2, 20.0}, std::pair{4, 100.0}, std::pair{8, 400.0}}) {
    const QFilter q = lowpass(order, fc, 1000.0);
    // A long signal and one shorter than the padding (the mirror image repeats).
    for (std::size_t n : {std::size_t{3000}, std::size_t{7}, std::size_t{1}}) {
      std::vector<double> x(n, 3.7), y(n);
      q.apply(x.data(), n, y.data());
      for (std::size_t k = 0; k < n; ++k) REQUIRE(y[k] == Approx(3.7).epsilon(1e-12));
    }
  }
}

TEST_CASE("The zero-phase low-pass is symmetric with eigenvalues |F(pi k/n)|^2 on the DCT basis",
          "[qfilter]") {
  const double fs = 1000.0;
  const QFilter q = lowpass(3, 60.0, fs);
  const std::size_t n = 64;
  const Eigen::MatrixXd Q = dense_of(q, n, false);
  REQUIRE((Q - Q.transpose()).cwiseAbs().maxCoeff() < 1e-13);
  // The mirror extension makes Q the 2n-periodic even convolution with f * f(-.): the DCT-II
  // vectors are its eigenvectors.
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::VectorXd c(n);
    for (std::size_t i = 0; i < n; ++i) c(i) = std::cos(kPi * k * (i + 0.5) / n);
    const double lambda = analytic_mag2(3, 60.0, fs, kPi * k / n);
    REQUIRE((Q * c - lambda * c).norm() < 1e-12 * c.norm());
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Q);
  REQUIRE(svd.singularValues()(0) <= 1.0 + 1e-13);
}

TEST_CASE("apply_transpose is the exact adjoint of apply", "[qfilter]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> N01;
  std::vector<QFilter> filters = {QFilter(), QFilter(QFilterSpec::parse("forget:0.93"), 1000.0),
                                  lowpass(2, 20.0, 1000.0), lowpass(5, 150.0, 1000.0)};
  for (const QFilter& q : filters) {
    for (std::size_t n : {std::size_t{1000}, std::size_t{9}}) {
      std::vector<double> x(n), y(n), Qx(n), Qty(n);
      for (auto& v : x) v = N01(rng);
      for (auto& v : y) v = N01(rng);
      q.apply(x.data(), n, Qx.data());
      q.apply_transpose(y.data(), n, Qty.data());
      double lhs = 0.0, rhs = 0.0, nqx = 0.0, ny = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        lhs += Qx[i] * y[i];
        rhs += x[i] * Qty[i];
        nqx += Qx[i] * Qx[i];
        ny += y[i] * y[i];
      }
      INFO(q.spec().to_string() << " n = " << n);
      REQUIRE(std::abs(lhs - rhs) <= 1e-12 * std::sqrt(nqx * ny));
    }
  }
  // In place (in == out) gives the same result.
  const QFilter q = lowpass(2, 20.0, 1000.0);
  std::vector<double> x(300), y(300);
  for (auto& v : x) v = N01(rng);
  q.apply_transpose(x.data(), x.size(), y.data());
  q.apply_transpose(x.data(), x.size(), x.data());
  for (std::size_t i = 0; i < x.size(); ++i) REQUIRE(x[i] == y[i]);
}

TEST_CASE("The dense matrix of apply() is C F^T F S", "[qfilter]") {
  const QFilter q = lowpass(3, 100.0, 1000.0);
  const std::size_t n = 60, P = q.edge_padding(), L = n + 2 * P;
  REQUIRE(P > n);  // the mirror image wraps around more than once
  const std::vector<double> f = q.forward_impulse_response(L);
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(L, L);
  for (std::size_t i = 0; i < L; ++i)
    for (std::size_t j = 0; j <= i; ++j) F(i, j) = f[i - j];
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(L, n);
  for (std::size_t k = 0; k < L; ++k)
    S(k, reflect(static_cast<long>(k) - static_cast<long>(P), n)) = 1.0;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, L);
  for (std::size_t i = 0; i < n; ++i) C(i, P + i) = 1.0;
  const Eigen::MatrixXd expected = C * F.transpose() * F * S;
  const Eigen::MatrixXd Q = dense_of(q, n, false), Qt = dense_of(q, n, true);
  REQUIRE((Q - expected).cwiseAbs().maxCoeff() < 1e-12);
  REQUIRE((Qt - expected.transpose()).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("Scalar Q filters", "[qfilter]") {
  const QFilter id;
  REQUIRE(id.is_identity());
  REQUIRE(id.is_scalar());
  REQUIRE(id.scalar() == 1.0);
  const QFilter f(QFilterSpec::parse("forget:0.9"), 1000.0);
  REQUIRE(!f.is_identity());
  REQUIRE(f.scalar() == 0.9);
  REQUIRE(f.response(1.0) == std::complex<double>(0.9));
  std::vector<double> x = {1.0, -2.0, 4.0};
  f.apply(x.data(), 3, x.data());
  REQUIRE(x == std::vector<double>{0.9, -1.8, 3.6});
  REQUIRE_THROWS_WITH(lowpass(2, 10.0, 1000.0).scalar(),
                      Catch::Contains("lowpass:2:10 is not a scalar filter"));
}

TEST_CASE("Q filter specs parse and print", "[qfilter]") {
  for (const char* t :
       {"none", "forget:0.95", "forget:1", "lowpass:2:50", "lowpass:3:12.5", "lowpass:8:0.1"}) {
    const QFilterSpec s = QFilterSpec::parse(t);
    REQUIRE(s.to_string() == t);
    REQUIRE(QFilterSpec::parse(s.to_string()).to_string() == t);
  }
  const QFilterSpec s = QFilterSpec::parse("lowpass:4:33.3");
  REQUIRE(s.kind == QFilterSpec::Kind::lowpass);
  REQUIRE(s.order == 4);
  REQUIRE(s.cutoff_hz == 33.3);
  REQUIRE(QFilterSpec::parse("forget:0.5").forgetting == 0.5);
}

TEST_CASE("Bad Q filter specs are refused with the option named", "[qfilter][bad-input]") {
  const auto syntax = Catch::Contains("expected none, forget:F or lowpass:ORDER:HZ");
  REQUIRE_THROWS_WITH(QFilterSpec::parse(""), syntax);
  REQUIRE_THROWS_WITH(QFilterSpec::parse("lowpass"), syntax);
  REQUIRE_THROWS_WITH(QFilterSpec::parse("highpass:2:50"),
                      Catch::Contains("--q highpass:2:50") && syntax);
  REQUIRE_THROWS_WITH(QFilterSpec::parse("forget"), syntax);
  REQUIRE_THROWS_WITH(QFilterSpec::parse("forget:0.5:1"), syntax);
  REQUIRE_THROWS_WITH(QFilterSpec::parse("lowpass:2"), syntax);
  REQUIRE_THROWS_WITH(QFilterSpec::parse("forget:abc"), Catch::Contains("\"abc\" is not a number"));
  REQUIRE_THROWS_WITH(QFilterSpec::parse("forget:"), Catch::Contains("\"\" is not a number"));
  REQUIRE_THROWS_WITH(QFilterSpec::parse("lowpass:two:50"),
                      Catch::Contains("order \"two\" is not an integer"));
  REQUIRE_THROWS_WITH(QFilterSpec::parse("lowpass:2.5:50"),
                      Catch::Contains("order \"2.5\" is not an integer"));
  REQUIRE_THROWS_WITH(QFilterSpec::parse("lowpass:2:50Hz"),
                      Catch::Contains("cutoff \"50Hz\" is not a number"));

  const double fs = 1000.0;
  REQUIRE_THROWS_WITH(QFilterSpec::parse("forget:0").validate(fs),
                      Catch::Contains("--q forget:0: forgetting factor 0: expected 0 < F <= 1"));
  REQUIRE_THROWS_WITH(QFilterSpec::parse("forget:1.5").validate(fs),
                      Catch::Contains("expected 0 < F <= 1"));
  REQUIRE_THROWS_WITH(QFilterSpec::parse("lowpass:0:50").validate(fs),
                      Catch::Contains("Butterworth order 0: expected 1..8"));
  REQUIRE_THROWS_WITH(QFilterSpec::parse("lowpass:9:50").validate(fs),
                      Catch::Contains("Butterworth order 9: expected 1..8"));
  REQUIRE_THROWS_WITH(QFilterSpec::parse("lowpass:2:0").validate(fs),
                      Catch::Contains("cutoff 0 Hz: expected > 0"));
  REQUIRE_THROWS_WITH(QFilterSpec::parse("lowpass:2:-5").validate(fs),
                      Catch::Contains("cutoff -5 Hz: expected > 0"));
  REQUIRE_THROWS_WITH(QFilterSpec::parse("lowpass:2:500").validate(fs),
                      Catch::Contains("cutoff 500 Hz is at or above the Nyquist frequency 500 Hz"));
  REQUIRE_THROWS_WITH(
      QFilterSpec::parse("lowpass:2:600").validate(fs),
      Catch::Contains("--q lowpass:2:600: cutoff 600 Hz is at or above the Nyquist frequency "
                      "500 Hz (sample rate 1000 Hz): expected 0 < cutoff < 500 Hz"));
  REQUIRE_THROWS_WITH(QFilter(QFilterSpec::parse("lowpass:2:499.9"), 800.0),
                      Catch::Contains("Nyquist frequency 400 Hz"));
  REQUIRE_THROWS_WITH(QFilterSpec::parse("none").validate(0.0),
                      Catch::Contains("sample rate 0 Hz: expected > 0"));
  REQUIRE_NOTHROW(QFilterSpec::parse("lowpass:2:499.9").validate(fs));
  std::vector<double> x(1);
  REQUIRE_THROWS_WITH(QFilter().apply(x.data(), 0, x.data()), Catch::Contains("at least 1 sample"));
}

TEST_CASE("The closed-form edges equal filtering the explicit padding", "[qfilter]") {
  // apply() and apply_transpose() replace the 2P padding samples by their weights (tabulated,
  // and folded onto the signal for the length the filter was designed for): the same operator
  // as apply_padded() to rounding, for every order, short and long signals, wrapped or not.
  // Rounding: both recursions accumulate errors of ~eps / (1 - r)^2 (r the slowest pole radius),
  // ~1e-11 relative at 0.7 Hz and 1 kHz; hence 1e-10.
  std::mt19937 rng(11);
  std::normal_distribution<double> N01(0.0, 1.0);
  for (int order : {1, 2, 3, 5, 8}) {
    for (double fc : {0.7, 20.0, 300.0}) {
      for (std::size_t designed : {std::size_t{0}, std::size_t{50}, std::size_t{3000}}) {
        QFilterSpec s;
        s.kind = QFilterSpec::Kind::lowpass;
        s.order = order;
        s.cutoff_hz = fc;
        const QFilter q(s, 1000.0, designed);
        for (std::size_t n : {std::size_t{1}, std::size_t{7}, std::size_t{50}, std::size_t{3000}}) {
          std::vector<double> x(n), a(n), b(n), at(n), bt(n);
          for (auto& v : x) v = N01(rng);
          q.apply(x.data(), n, a.data());
          q.apply_padded(x.data(), n, b.data());
          q.apply_transpose(x.data(), n, at.data());
          q.apply_transpose_padded(x.data(), n, bt.data());
          double scale = 0.0, diff = 0.0, diff_t = 0.0;
          for (std::size_t i = 0; i < n; ++i) {
            scale = std::max({scale, std::abs(b[i]), std::abs(bt[i])});
            diff = std::max(diff, std::abs(a[i] - b[i]));
            diff_t = std::max(diff_t, std::abs(at[i] - bt[i]));
          }
          INFO(s.to_string() << " designed for " << designed << ", n = " << n
                             << ", P = " << q.edge_padding());
          REQUIRE(diff <= 1e-10 * std::max(1.0, scale));
          REQUIRE(diff_t <= 1e-10 * std::max(1.0, scale));
        }
      }
    }
  }
}
