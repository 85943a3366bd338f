#pragma once
// The linear solves of a learning limit's sensitivity: (I - G) x = b, or with G^T, for one
// axis' lifted iteration G given matrix-free (krylov.hpp). With rho(G) < 1 the fixed point of
// v = G v + c is x = (I - G)^{-1} c; the adjoint of a quantity of the limit solves the
// transposed system. Restarted GMRES (modified Gram-Schmidt, Givens rotations): I - G is
// nonsymmetric, and where the learning converges slowly (sigma close to 1) plain fixed-point
// iteration would take thousands of applications where GMRES takes tens.
#include <cstddef>
#include <vector>

#include "pdilc/analysis/krylov.hpp"

namespace pdilc {

struct FixedPointSolve {
  bool converged = false;
  double residual = 0.0;  // ||b - (I - G) x|| / ||b|| at the returned x
  int applications = 0;   // of G (or G^T)
};

// Solves (I - G) x = b (transpose: (I - G^T) x = b) to relative residual `tol` within
// `max_applications` applications, from x = 0 (x is resized to G.dim). restart: the Krylov
// basis size before a restart.
FixedPointSolve solve_fixed_point(const LinearMap& G, bool transpose, const std::vector<double>& b,
                                  std::vector<double>& x, double tol = 1e-13,
                                  int max_applications = 3000, int restart = 150);

}  // namespace pdilc
