#pragma once
// Continuous-time SISO transfer function G(s) = num(s) / den(s), coefficients in descending
// powers of s, and its conversion to state space.
#include <Eigen/Dense>
#include <complex>
#include <string>
#include <vector>

namespace pdilc {

struct TransferFunction {
  std::vector<double> num;  // b_m s^m + ... + b_0, descending powers of s
  std::vector<double> den;  // a_n s^n + ... + a_0, descending powers of s

  // Throws pdilc::Error naming `where` unless the coefficients are finite, the leading
  // denominator coefficient is non-zero, and the function is proper (deg num <= deg den).
  void validate(const std::string& where) const;

  int order() const { return static_cast<int>(den.size()) - 1; }
  std::complex<double> eval(std::complex<double> s) const;
  double dc_gain() const;  // G(0); +-inf when den(0) == 0
  std::vector<std::complex<double>> poles() const;
  std::vector<std::complex<double>> zeros() const;
  bool is_stable() const;  // every pole strictly in the left half plane
};

// The series connection a(s) b(s): numerators and denominators multiplied (no cancellation).
TransferFunction series(const TransferFunction& a, const TransferFunction& b);
// The product of two polynomials in descending powers.
std::vector<double> polynomial_product(const std::vector<double>& p, const std::vector<double>& q);

// Roots of a polynomial with real coefficients in descending powers (companion matrix).
std::vector<std::complex<double>> polynomial_roots(const std::vector<double>& coeffs);

// x' = A x + B u, y = C x + D u.
struct ContinuousStateSpace {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  double D = 0.0;
  int order() const { return static_cast<int>(A.rows()); }
};

// Controllable canonical realisation of a validated, proper transfer function. Leading zeros of
// num are dropped; den is normalised to monic.
ContinuousStateSpace to_state_space(const TransferFunction& tf);

// Formats a list of complex numbers as "-1.23, -4.5+2.1j" for messages and reports.
std::string format_complex_list(const std::vector<std::complex<double>>& values, int precision = 6);

}  // namespace pdilc
