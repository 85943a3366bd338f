#include "pdilc/learning/norm_optimal.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "pdilc/base/error.hpp"

namespace pdilc {

NormOptimalLaw::NormOptimalLaw(const LoopModel& model, double weight)
    : ModelLaw(model), w_(weight), n_(model.samples()) {
  require(std::isfinite(weight) && weight > 0.0, "norm-optimal weight w = ", weight,
          ": expected w > 0 [µm^2 per input unit^2]");
  const LearnedSignalLoop& ss = model.state_space();
  nx_ = static_cast<int>(ss.A.rows());
  const int nx = nx_;
  A_.resize(static_cast<std::size_t>(nx * nx));
  B_.resize(static_cast<std::size_t>(nx));
  C_.resize(static_cast<std::size_t>(nx));
  for (int i = 0; i < nx; ++i) {
    B_[i] = ss.B(i);
    C_[i] = ss.C(i);
    for (int j = 0; j < nx; ++j) A_[i * nx + j] = ss.A(i, j);
  }
  // The Riccati recursion, backward from K(N) = 0 (no cost on xi(N): z(N) is outside the trial).
  F_.assign(n_ * static_cast<std::size_t>(nx), 0.0);
  beta_.assign(n_, 0.0);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nx, nx);
  const Eigen::MatrixXd CtC = ss.C.transpose() * ss.C;
  for (std::size_t k = n_; k-- > 0;) {
    const Eigen::VectorXd KB = K * ss.B;
    const double beta = w_ + ss.B.dot(KB);
    const Eigen::RowVectorXd F = (KB.transpose() * ss.A) / beta;
    beta_[k] = beta;
    for (int j = 0; j < nx; ++j) F_[k * nx + j] = F(j);
    Eigen::MatrixXd Kn = CtC + ss.A.transpose() * K * ss.A - beta * F.transpose() * F;
    K = 0.5 * (Kn + Kn.transpose());  // symmetric by construction; keep rounding from skewing it
  }
}

void NormOptimalLaw::solve(const double* r, const double* s, double* delta) const {
  const int nx = nx_;
  thread_local std::vector<double> f, g, gn, xi, xn;
  f.resize(n_), g.assign(nx, 0.0), gn.resize(nx), xi.assign(nx, 0.0), xn.resize(nx);
  // Anticausal pass: the costate g(k) from g(N) = 0.
  for (std::size_t k = n_; k-- > 0;) {
    const double* F = &F_[k * nx];
    double btg = 0.0;
    for (int i = 0; i < nx; ++i) btg += B_[i] * g[i];
    const double drive = (s ? w_ * s[k] : 0.0) + btg;  // w s(k) + B^T g(k+1)
    f[k] = drive / beta_[k];
    const double rk = r ? r[k] : 0.0;
    for (int j = 0; j < nx; ++j) {
      double acc = C_[j] * rk - F[j] * drive;
      for (int i = 0; i < nx; ++i) acc += A_[i * nx + j] * g[i];  // (A^T g)(j)
      gn[j] = acc;
    }
    g.swap(gn);
  }
  // Causal pass through the model from xi(0) = 0.
  for (std::size_t k = 0; k < n_; ++k) {
    const double* F = &F_[k * nx];
    double fx = 0.0;
    for (int i = 0; i < nx; ++i) fx += F[i] * xi[i];
    const double d = f[k] - fx;
    delta[k] = d;
    for (int i = 0; i < nx; ++i) {
      double acc = B_[i] * d;
      for (int j = 0; j < nx; ++j) acc += A_[i * nx + j] * xi[j];
      xn[i] = acc;
    }
    xi.swap(xn);
  }
}

void NormOptimalLaw::increment(const double* e, double* delta) const { solve(e, nullptr, delta); }

void NormOptimalLaw::increment_transpose(const double* y, double* out) const {
  // L^T = P (P^T P + w I)^{-1}: solve with r = 0, s = y / w, then one pass through the model.
  thread_local std::vector<double> s, d;
  s.resize(n_), d.resize(n_);
  for (std::size_t k = 0; k < n_; ++k) s[k] = y[k] / w_;
  solve(nullptr, s.data(), d.data());
  model().apply(d.data(), out);
}

std::string NormOptimalLaw::describe() const {
  std::ostringstream os;
  os.precision(6);
  os << "norm-optimal, w = " << w_;
  return os.str();
}

}  // namespace pdilc
