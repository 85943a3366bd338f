#pragma once
// Eigenvalue machinery for the lifted iteration G (docs/convergence.md, sections 2 and 3): Arnoldi
// and dense spectral radii of G, and G as a dense matrix for small dimensions; the largest
// eigenvalue of a symmetric operator (sigma = ||G||_2 from G^T G) is pdilc/sim/lanczos.hpp.
#include <Eigen/Dense>
#include <functional>
#include <vector>

#include "pdilc/analysis/lifted_operator.hpp"
#include "pdilc/sim/lanczos.hpp"

namespace pdilc {

// A square linear map given by its actions: one axis' lifted iteration, or the coupled iteration
// of both axes (cross-coupled learning). The functions may keep scratch: one map per thread.
struct LinearMap {
  std::size_t dim = 0;
  std::function<void(const double*, double*)> apply;            // out = G v
  std::function<void(const double*, double*)> apply_transpose;  // out = G^T v
};
LinearMap as_linear_map(LiftedIteration& it);

// The largest |eigenvalue| of G (or G^T) by Spectra's Arnoldi, or -1 if it did not converge
// within max_applications; `applications` is increased by the operations used.
double arnoldi_rho(const LinearMap& G, bool transpose, double tol, int max_applications,
                   int& applications);
double arnoldi_rho(LiftedIteration& it, bool transpose, double tol, int max_applications,
                   int& applications);
// The same from a start vector (a warm start: G.dim entries, not all zero), e.g. the top singular
// vector Lanczos found for sigma, instead of Spectra's random one.
double arnoldi_rho(const LinearMap& G, bool transpose, double tol, int max_applications,
                   int& applications, const double* start);

Eigen::MatrixXd dense_iteration_matrix(const LinearMap& G);  // G, column by column
Eigen::MatrixXd dense_iteration_matrix(LiftedIteration& it);
double dense_rho(const Eigen::MatrixXd& G);  // -1 if the solver failed

}  // namespace pdilc
