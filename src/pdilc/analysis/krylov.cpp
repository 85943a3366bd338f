// GCC 12 reports a false -Wuse-after-free inside Eigen's aligned_free when it inlines Spectra's
// UpperHessenbergEigen (a known GCC 12 false positive); the location is in Eigen's header, so the
// suppression has to be in effect before the first Eigen include.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#pragma GCC diagnostic ignored "-Wuse-after-free"
#endif
#include "pdilc/analysis/krylov.hpp"

#include <Spectra/GenEigsSolver.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace pdilc {

namespace {

// G or G^T as Spectra's operator concept.
struct ArnoldiOp {
  using Scalar = double;
  const LinearMap* G;
  bool transpose;
  Eigen::Index rows() const { return static_cast<Eigen::Index>(G->dim); }
  Eigen::Index cols() const { return rows(); }
  void perform_op(const double* x, double* y) const {
    if (transpose)
      G->apply_transpose(x, y);
    else
      G->apply(x, y);
  }
};

}  // namespace

LinearMap as_linear_map(LiftedIteration& it) {
  LinearMap G;
  G.dim = it.dim();
  G.apply = [&it](const double* v, double* out) { it.apply(v, out); };
  G.apply_transpose = [&it](const double* v, double* out) { it.apply_transpose(v, out); };
  return G;
}

double arnoldi_rho(LiftedIteration& it, bool transpose, double tol, int max_applications,
                   int& apps) {
  return arnoldi_rho(as_linear_map(it), transpose, tol, max_applications, apps);
}

double arnoldi_rho(const LinearMap& G, bool transpose, double tol, int max_applications,
                   int& apps) {
  return arnoldi_rho(G, transpose, tol, max_applications, apps, nullptr);
}

double arnoldi_rho(const LinearMap& G, bool transpose, double tol, int max_applications, int& apps,
                   const double* start) {
  ArnoldiOp op{&G, transpose};
  const auto n = static_cast<Eigen::Index>(G.dim);
  // A wide basis: the largest eigenvalues of these iteration matrices cluster near the unit
  // circle, and 10 wanted / 100 basis vectors converge several times faster than 3 / 40 (N = 2000,
  // low-pass Q: 730 instead of 3000-9000 applications).
  const Eigen::Index ncv = std::min<Eigen::Index>(n, 100),
                     nev = std::min<Eigen::Index>(10, ncv - 2);
  Spectra::GenEigsSolver<ArnoldiOp> solver(op, nev, ncv);
  if (start)
    solver.init(start);
  else
    solver.init();
  const Eigen::Index maxit = std::max<Eigen::Index>(1, max_applications / (ncv - nev));
  solver.compute(Spectra::SortRule::LargestMagn, maxit, tol);
  apps += static_cast<int>(solver.num_operations());
  if (solver.info() != Spectra::CompInfo::Successful) return -1.0;
  return solver.eigenvalues().cwiseAbs().maxCoeff();
}

Eigen::MatrixXd dense_iteration_matrix(LiftedIteration& it) {
  return dense_iteration_matrix(as_linear_map(it));
}

Eigen::MatrixXd dense_iteration_matrix(const LinearMap& G) {
  const std::size_t d = G.dim;
  Eigen::MatrixXd M(d, d);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(d), col(d);
  for (std::size_t j = 0; j < d; ++j) {
    e(j) = 1.0;
    G.apply(e.data(), col.data());
    M.col(j) = col;
    e(j) = 0.0;
  }
  return M;
}

double dense_rho(const Eigen::MatrixXd& G) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(G, false);
  if (es.info() != Eigen::Success) return -1.0;
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace pdilc
