#pragma once
// pdilc's one symmetric eigen-solver: the largest eigenvalue of a symmetric operator given only
// as "apply" (thick-restart Lanczos). Used for the induced 2-norm of the lifted learning
// iteration (sigma = sqrt(lambda_max(G^T G))) and of the lifted loop itself (||P_N||_2, the
// gradient law's step bound).
#include <Eigen/Dense>
#include <cstddef>
#include <functional>
#include <vector>

namespace pdilc {

struct TopEigen {
  double theta = 0.0;     // the largest Ritz value: a Rayleigh quotient, a lower bound
  double residual = 0.0;  // its residual norm ||A x - theta x||
  int applications = 0;   // of the operator
  bool converged = false;
  Eigen::VectorXd vector;  // the Ritz vector (unit norm)
};

// Thick-restart Lanczos with full (DGKS) reorthogonalisation (Krylov-Schur for symmetric
// matrices) on op (n -> n): stops when residual <= tol * |theta| or after max_applications.
// Written here rather than with Spectra's SymEigsSolver because a bounded budget must still
// return the best Ritz value and its residual (Spectra returns nothing unless converged).
TopEigen lanczos_top(const std::function<void(const double*, double*)>& op, std::size_t n,
                     std::vector<double> x0, double tol, int max_applications, int basis, int keep);

}  // namespace pdilc
