#include "pdilc/sim/lanczos.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace pdilc {

TopEigen lanczos_top(const std::function<void(const double*, double*)>& op, std::size_t n,
                     std::vector<double> x0, double tol, int max_apps, int basis, int keep) {
  TopEigen out;
  const int k = std::max(3, std::min<int>(basis, static_cast<int>(n)));
  keep = std::max(1, std::min(keep, k - 2));
  Eigen::MatrixXd V(n, k + 1);
  Eigen::MatrixXd Hm = Eigen::MatrixXd::Zero(k, k);
  Eigen::Map<Eigen::VectorXd> x(x0.data(), n);
  V.col(0) = x / x.norm();
  Eigen::VectorXd w(n), h(k), h2(k);
  int start = 0;  // first basis vector whose image is not yet projected
  for (;;) {
    double beta = 0.0;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es;
    int j = start;
    for (; j < k; ++j) {
      op(V.col(j).data(), w.data());
      ++out.applications;
      // Classical Gram-Schmidt against the whole basis, repeated when the first pass cancelled
      // most of w (the DGKS criterion, ||w_new|| < ||w_old|| / sqrt(2)).
      auto Vj = V.leftCols(j + 1);
      const double before = w.norm();
      h.head(j + 1).noalias() = Vj.transpose() * w;
      w.noalias() -= Vj * h.head(j + 1);
      if (w.norm() < before / std::sqrt(2.0)) {
        h2.head(j + 1).noalias() = Vj.transpose() * w;
        w.noalias() -= Vj * h2.head(j + 1);
        h.head(j + 1) += h2.head(j + 1);
      }
      Hm.col(j).head(j + 1) = h.head(j + 1);
      Hm.row(j).head(j + 1) = h.head(j + 1).transpose();
      beta = w.norm();
      es.compute(Hm.topLeftCorner(j + 1, j + 1));
      const double theta = es.eigenvalues()(j);
      const double res = beta * std::abs(es.eigenvectors()(j, j));
      out.theta = theta;
      out.residual = res;
      const bool done = res <= tol * std::abs(theta) || beta <= 1e-300;
      if (done || out.applications >= max_apps) {
        out.converged = done;
        out.vector = V.leftCols(j + 1) * es.eigenvectors().col(j);
        return out;
      }
      V.col(j + 1) = w / beta;
    }
    // Thick restart: keep the `keep` largest Ritz vectors and the residual direction.
    const Eigen::MatrixXd S = es.eigenvectors().rightCols(keep);
    const Eigen::VectorXd th = es.eigenvalues().tail(keep);
    const Eigen::MatrixXd kept = V.leftCols(k) * S;
    V.leftCols(keep) = kept;
    V.col(keep) = V.col(k);
    Hm.setZero();
    for (int i = 0; i < keep; ++i) Hm(i, i) = th(i);
    start = keep;
  }
}

}  // namespace pdilc
