#pragma once
// Convergence of cross-coupled ILC's joint iteration of both axes (coupled_iteration.hpp). The
// per-axis analysis (convergence.hpp) of a CCILC setup analyses each axis' own learning with the
// coupling removed: it certifies TDILC with the same gains, not CCILC. This one analyses the
// iteration CCILC runs on v = [v_x; v_y]:
//  - rho: with a scalar Q and lead 1, G is block lower-triangular in time with 2 x 2 diagonal
//    blocks D_i = q (I - diag(a_a h_a(1)) - a_c g(i+1) g(i+1)^T diag(h_a(1))), so rho is the
//    largest |eigenvalue| of the D_i (exact); otherwise Arnoldi or dense on G and G^T;
//  - sigma = ||G||_2 by Lanczos on G^T G (a dense SVD for small dimensions);
//  - the frozen-direction bound: for a contour direction g held constant over a long trial the
//    iteration is LTI with the 2 x 2 symbol Q (I - L H), H = diag(H_x, H_y),
//    L = diag(L_x, L_y) + L_c g g^T; its sup over the frequencies and the contour's directions
//    (1 degree bins of the gains along the trajectory) is exact for a straight contour, and an
//    indicator, not a bound, where the gains vary in time (curves, corners).
// With the circular gains (eq. (12)) the operator is their linearisation at e = 0.
#include <string>

#include "pdilc/analysis/convergence.hpp"
#include "pdilc/geometry/contour_error.hpp"

namespace pdilc {

struct CoupledConvergence {
  std::size_t samples = 0;    // N
  std::size_t dimension = 0;  // 2 (N - m)
  int lead = 1;
  std::string coupling;                     // the estimator of the coupling gains
  bool linearised = false;                  // circular gains: the linearisation at e = 0
  double contour_a = 0.0, contour_b = 0.0;  // a_c, b_c of eq. (C3)
  bool feedback_stable = true;

  double spectral_radius = 0.0;
  RhoMethod rho_method = RhoMethod::skipped;
  bool rho_reliable = false;
  std::string rho_note;
  double norm2 = 0.0, norm2_rel_accuracy = 0.0;
  bool norm2_converged = false;
  int norm2_applications = 0;
  bool freq_valid = false;
  double freq_sup = 0.0;            // the frozen-direction bound
  double freq_peak_hz = 0.0;        // where it peaks [Hz] ...
  double freq_direction_deg = 0.0;  // ... and at which contour direction (of the gain vector)
  int directions = 0;               // 1-degree bins of contour directions examined

  bool asymptotically_stable = false;  // rho < 1 (or sigma < 1 when rho is unreliable)
  bool monotonic = false;              // sigma < 1
  std::string explanation;             // what this certifies, in words
  std::string summary() const;         // one line
};

// setup: a CCILC setup; reference: the trajectory's contour (make_contour_reference). x, y: the
// axes' linear feedback loops. Throws pdilc::Error for another controller or a size mismatch.
CoupledConvergence analyze_coupled(const AxisLoop& x, const AxisLoop& y, const LearningSetup& setup,
                                   const ContourReference& reference,
                                   const AnalysisOptions& options = {});

}  // namespace pdilc
