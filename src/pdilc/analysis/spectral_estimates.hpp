#pragma once
// sigma = ||G||_2 and rho of a lifted iteration given as a LinearMap (one axis' iteration, or the
// coupled iteration of both axes), as docs/convergence.md, sections 2 and 3, describe: a dense
// SVD for small dimensions, else thick-restart Lanczos on G^T G; rho from Arnoldi (or dense
// eigenvalues) of G and of G^T, which must agree, else reported as its upper bound sigma.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "pdilc/analysis/convergence.hpp"
#include "pdilc/analysis/krylov.hpp"

namespace pdilc {

struct Norm2Estimate {
  double norm2 = 0.0;         // sigma (a Rayleigh-Ritz value: a lower bound)
  double rel_accuracy = 0.0;  // |sigma_true - sigma| / sigma <= this
  bool converged = false;
  int applications = 0;  // of G^T G (0 for the dense SVD)
  Eigen::VectorXd top;   // the top right singular vector (unit norm)
};
// dense: G as a matrix (non-empty: the SVD is used), else Lanczos from x0.
Norm2Estimate estimate_norm2(const LinearMap& G, const Eigen::MatrixXd& dense,
                             std::vector<double> x0, const AnalysisOptions& o);

// A start vector near the top singular vector of a Toeplitz section: in each of `blocks` equal
// blocks of the d entries, a half-sine window times cos(theta_peak i), plus 1% of a fixed
// pseudo-random vector.
std::vector<double> lanczos_start(std::size_t d, double theta_peak, int blocks = 1);

struct RhoEstimate {
  double rho = 0.0;
  RhoMethod method = RhoMethod::skipped;
  bool reliable = false;
  int applications = 0;  // of G and G^T by Arnoldi
  std::string note;      // how rho was obtained, in words
};
// small: Arnoldi is skipped (dense from the start). dense: G as a matrix, filled here when the
// dense fallback needs it. sigma_upper: sigma (1 + accuracy), the bound reported when no method
// gives agreeing eigenvalues.
RhoEstimate estimate_rho(const LinearMap& G, Eigen::MatrixXd& dense, bool small, double sigma_upper,
                         const AnalysisOptions& o);

// Warm starts of the two Arnoldi runs (empty: Spectra's random start) and their budget.
struct ArnoldiStarts {
  Eigen::VectorXd right;     // for G: the top right singular vector (sigma's Lanczos vector)
  Eigen::VectorXd left;      // for G^T: the top left singular vector, G right / ||G right||
  int max_applications = 0;  // per run; 0: o.rho_max_applications
};
RhoEstimate estimate_rho(const LinearMap& G, Eigen::MatrixXd& dense, bool small, double sigma_upper,
                         const AnalysisOptions& o, const ArnoldiStarts& starts);

}  // namespace pdilc
