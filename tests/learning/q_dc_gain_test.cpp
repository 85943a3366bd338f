// The low-pass Q with a DC gain q < 1 (Q = q C F^T F S): every operator the code uses is q times
// the unit-gain low-pass's, built independently from the impulse response of F; the text form
// lowpass:ORDER:HZ:F round-trips and its bad DC gain is refused naming the field.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>

#include "pdilc/base/error.hpp"
#include "pdilc/learning/q_filter.hpp"
#include "tests/learning/q_filter_dense.hpp"

using namespace pdilc;
using pdilc::test::dense_of;
using pdilc::test::reflect;

namespace {

// C F^T F S from the causal filter's impulse response (unit DC gain).
Eigen::MatrixXd unit_lowpass_matrix(const QFilter& q, std::size_t n) {
  const std::size_t P = q.edge_padding(), L = n + 2 * P;
  const std::vector<double> f = q.forward_impulse_response(L);
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(L, L);
  for (std::size_t i = 0; i < L; ++i)
    for (std::size_t j = 0; j <= i; ++j) F(i, j) = f[i - j];
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(L, n);
  for (std::size_t k = 0; k < L; ++k)
    S(k, reflect(static_cast<long>(k) - static_cast<long>(P), static_cast<long>(n))) = 1.0;
  return (F.transpose() * F * S).middleRows(P, n);
}

}  // namespace

TEST_CASE("a low-pass with DC gain q is q times the unit-gain low-pass", "[qfilter]") {
  const double fs = 1000.0, q = 0.97;
  // n = 300 with P < n (the tabulated edges), n = 40 with P > n (the mirror image wraps).
  for (const char* text : {"lowpass:2:20:0.97", "lowpass:3:100:0.97"}) {
    const QFilterSpec spec = QFilterSpec::parse(text);
    REQUIRE(spec.forgetting == q);
    QFilterSpec unit_spec = spec;
    unit_spec.forgetting = 1.0;
    for (std::size_t n : {std::size_t{300}, std::size_t{40}}) {
      const QFilter Q(spec, fs, n), Q1(unit_spec, fs, n);
      INFO(text << ", n = " << n << ", P = " << Q.edge_padding());
      const Eigen::MatrixXd expected = q * unit_lowpass_matrix(Q1, n);
      // The unit filter is the documented construction (q_filter_test); the scaled one is q times
      // it in every form: apply, its adjoint, and the explicit padding's reference.
      REQUIRE((dense_of(Q1, n, false, false) - expected / q).cwiseAbs().maxCoeff() < 1e-12);
      REQUIRE((dense_of(Q, n, false, false) - expected).cwiseAbs().maxCoeff() < 1e-12);
      REQUIRE((dense_of(Q, n, true, false) - expected.transpose()).cwiseAbs().maxCoeff() < 1e-12);
      REQUIRE((dense_of(Q, n, false, true) - expected).cwiseAbs().maxCoeff() < 1e-12);
      REQUIRE((dense_of(Q, n, true, true) - expected.transpose()).cwiseAbs().maxCoeff() < 1e-12);
      // A constant passes scaled by q (the mirror extension keeps it constant at the edges).
      std::vector<double> c(n, 2.5);
      Q.apply(c.data(), n, c.data());
      for (double v : c) REQUIRE(v == Approx(q * 2.5).epsilon(1e-12));
    }
    // The frequency response: q at DC, q |F|^2 elsewhere; the forward impulse response is F's.
    const QFilter Q(spec, fs), Q1(unit_spec, fs);
    REQUIRE(Q.response(0.0).real() == Approx(q).epsilon(1e-12));
    REQUIRE(Q.response(0.0).imag() == 0.0);
    REQUIRE(Q.dc_gain() == q);
    for (double w : {0.01, 0.1, 0.5, 2.0})
      REQUIRE(Q.response(w).real() == Approx(q * Q1.response(w).real()).epsilon(1e-14));
    REQUIRE(Q.forward_impulse_response(50) == Q1.forward_impulse_response(50));
    REQUIRE_FALSE(Q.is_scalar());
  }
}

TEST_CASE("lowpass:ORDER:HZ:F round-trips, lowpass:ORDER:HZ is F = 1", "[qfilter]") {
  for (const char* t : {"lowpass:2:4.6536:0.985", "lowpass:1:50:0.5", "lowpass:8:0.1:0.001"}) {
    const QFilterSpec s = QFilterSpec::parse(t);
    REQUIRE(s.kind == QFilterSpec::Kind::lowpass);
    REQUIRE(s.to_string() == t);
    REQUIRE(QFilterSpec::parse(s.to_string()).forgetting == s.forgetting);
    REQUIRE_NOTHROW(s.validate(1000.0));
  }
  REQUIRE(QFilterSpec::parse("lowpass:2:50").forgetting == 1.0);
  REQUIRE(QFilterSpec::parse("lowpass:2:50:1").to_string() == "lowpass:2:50");
  REQUIRE(QFilterSpec::parse("lowpass:2:50:0.99").cutoff_hz == 50.0);
}

TEST_CASE("a low-pass DC gain outside 0 < q <= 1 is refused naming the field",
          "[qfilter][bad-input]") {
  const double fs = 1000.0;
  for (const char* t : {"lowpass:2:50:1.5", "lowpass:2:50:0", "lowpass:2:50:-0.2"}) {
    INFO(t);
    REQUIRE_THROWS_WITH(QFilter(QFilterSpec::parse(t), fs),
                        Catch::StartsWith(std::string("--q ") + t +
                                          ": DC gain (forgetting "
                                          "factor) ") &&
                            Catch::EndsWith(": expected 0 < F <= 1 (lowpass:ORDER:HZ:F)"));
  }
  REQUIRE_THROWS_WITH(QFilterSpec::parse("lowpass:2:50:abc"),
                      Catch::Contains("--q lowpass:2:50:abc: DC gain \"abc\" is not a number "
                                      "(lowpass:ORDER:HZ:F, 0 < F <= 1)"));
  REQUIRE_THROWS_WITH(QFilterSpec::parse("lowpass:2:50:nan"),
                      Catch::Contains("DC gain \"nan\" is not a number"));
  REQUIRE_THROWS_WITH(QFilterSpec::parse("lowpass:2:50:0.9:1"),
                      Catch::Contains("expected none, forget:F or lowpass:ORDER:HZ[:F]"));
}
