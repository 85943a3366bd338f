#pragma once
// Convergence analysis of the learning iteration of each axis (eqs. (21)-(24);
// docs/convergence.md):
//  - the spectral radius rho of the lifted iteration matrix G (eq. (23): asymptotic stability),
//  - its induced 2-norm sigma = ||G||_2 (monotonic convergence in l2),
//  - the frequency-domain bound sup_w |Q(e^jw) (1 - L(e^jw) H(e^jw))|, L(z) = a z^m + b z^(m-1),
//  - the first Markov parameter p1 = h(1).
// What the numbers mean in words is report/convergence_explanation.hpp; where the iteration goes
// (eq. (24)) is converged_prediction.hpp.
// G is exactly the iteration learning_update() runs (pdilc/analysis/lifted_operator.hpp), applied
// matrix-free in O(N): nothing N x N is formed unless the dimension is small.
// Outcomes are values: a diverging or unresolved case is a report, not an exception; bad input
// (a feedback-only setup, a PDILC sample count that does not match its grid, bad options)
// throws pdilc::Error naming the argument.
#include <string>
#include <vector>

#include "pdilc/learning/learning_setup.hpp"
#include "pdilc/sim/closed_loop.hpp"

namespace pdilc {

struct AnalysisOptions {
  bool spectral_radius = true;  // compute rho
  bool norm2 = true;            // compute sigma (Lanczos on G^T G)
  bool frequency = true;        // compute the frequency-domain bound
  // Lanczos (thick restart) on G^T G: stop when the Ritz residual ||r|| <= tol * theta
  // (theta ~ sigma^2), or after max_applications applications of G^T G. The reported accuracy
  // is ||r|| / (2 theta) (<= tol / 2); the actual error is typically near its square (measured:
  // 4e-10 and 1.2e-9 at N = 100 000 with tol = 1e-6), because the Ritz value converges twice as
  // fast as the vector.
  double norm2_tolerance = 1e-6;
  int norm2_max_applications = 300;
  int lanczos_basis = 16;  // Krylov basis size per cycle
  int lanczos_keep = 4;    // Ritz vectors kept at a restart
  // Arnoldi (Spectra GenEigsSolver) on G and on G^T, where G is not triangular.
  double rho_tolerance = 1e-10;
  int rho_max_applications = 3000;  // per run
  double rho_agreement = 1e-6;      // relative agreement of the G and G^T runs for a reliable rho
  // Long trials, non-triangular G: the eigenvalues of G cluster towards the top of its spectrum as
  // N grows (Arnoldi needs ever more applications: 3000 do not resolve N = 60 000), so above this
  // dimension Arnoldi is not run where sigma < 1 already bounds rho below 1, and otherwise gets a
  // budget of rho_max_applications * rho_arnoldi_dimension / dimension applications, which keeps
  // the analysis O(N). Below it, nothing changes.
  std::size_t rho_arnoldi_dimension = 20000;
  // Start Arnoldi on G from sigma's top right singular vector, and on G^T from the top left one
  // (near the top eigenvectors when G is close to normal), instead of a random vector.
  bool rho_warm_start = true;
  // Keep sigma's top right singular vector in AxisConvergence::norm2_right (N doubles): what
  // sigma's exact gradient needs (limit_gradient.hpp, norm2_gradient).
  bool keep_norm2_vector = false;
  std::size_t dense_always = 200;  // dimension up to which rho and sigma are computed densely
  std::size_t dense_limit = 600;   // dense fallback for rho when Arnoldi fails
  int frequency_points = 2048;     // grid points (linear) + half as many (logarithmic)
  // The band learning must shrink, away from DC: band_sup is the frequency bound over
  // [band_hz, Nyquist] (Hz of the learning grid; PDILC: at the nominal master speed). 0: not
  // computed. With integral action the bound is 1 at 0 Hz for any Q of unit DC gain, and sigma
  // tends to it as the trial grows; above band_hz it does not depend on N
  // (docs/convergence.md, section 12).
  double band_hz = kDefaultBandHz;
  static constexpr double kDefaultBandHz = 0.1;
  void validate() const;  // throws naming the field
};

enum class RhoMethod {
  structure,  // G lower-triangular: eigenvalues on its diagonal (exact)
  symmetric,  // G symmetric (a model-based law on its own model, scalar Q): rho = sigma
  arnoldi,    // Arnoldi on G and G^T agree
  dense,      // dense eigenvalues of G and G^T agree
  bound,      // no reliable eigenvalue: spectral_radius is sigma, an upper bound
  skipped     // not requested
};
const char* to_string(RhoMethod m);

struct AxisConvergence {
  int axis = 0;                  // 0 = x, 1 = y
  bool position_domain = false;  // PDILC (G acts on the position grid)
  std::size_t samples = 0;       // N time samples of the trial
  std::size_t grid_points = 0;   // M (TDILC: N)
  std::size_t dimension = 0;     // M - m: size of G
  int lead = 1;                  // m
  std::string law = "pd";        // the learning law: pd (eq. (20)) or ModelLaw::describe()
  double a = 0.0, b = 0.0;       // learning coefficients of eq. (20) (0 for a model-based law)
  double q_dc = 1.0;             // Q at zero frequency (forgetting factor, or 1)
  bool feedback_stable = true;   // the feedback loop alone
  double feedback_pole_radius = 0.0;

  // eq. (23): asymptotically stable iff rho < 1.
  double spectral_radius = 0.0;
  RhoMethod rho_method = RhoMethod::skipped;
  bool rho_reliable = false;  // false: an ill-conditioned or unresolved eigenproblem
  std::size_t rho_node = 0;   // structure: the diagonal entry of largest modulus
  std::string rho_note;       // how rho was obtained, in words
  int rho_applications = 0;   // applications of G and G^T by Arnoldi
  // Induced 2-norm: ||v_{j+1} - v_inf|| <= sigma ||v_j - v_inf|| (monotonic when < 1).
  double norm2 = 0.0;               // a Rayleigh-Ritz value: a lower bound, accurate to
  double norm2_rel_accuracy = 0.0;  // this relative bound (|sigma_true - norm2| / norm2)
  bool norm2_converged = false;
  int norm2_applications = 0;       // applications of G^T G
  std::vector<double> norm2_right;  // sigma's top right singular vector (keep_norm2_vector)
  // Energy of the top right singular vector (the worst-case direction) in the first and last 2%
  // of the grid: near 1 when sigma is set by the trial's ends rather than by its interior.
  double sigma_start_share = 0.0, sigma_end_share = 0.0;
  // Frequency domain: sup_w |Q (1 - L H)|; PDILC: the LTI equivalent at the nominal speed.
  bool freq_valid = false;  // false when the feedback loop is unstable (no H(e^jw))
  bool freq_exact = false;  // TDILC, or PDILC with dx = the master's travel per sample
  double freq_sup = 0.0;
  double freq_peak_rad = 0.0;  // [rad per grid step]
  double freq_peak_hz = 0.0;   // [Hz] (PDILC: at the nominal master speed)
  // The bound over [band_hz, Nyquist] (AnalysisOptions::band_hz; valid with freq_valid and
  // band_hz > 0), and where it peaks [Hz].
  double band_hz = 0.0;
  double band_sup = 0.0;
  double band_peak_hz = 0.0;
  bool toeplitz = false;  // G is exactly a Toeplitz section: sigma <= freq_sup
  // Markov parameters of the closed loop from learned signal to output [µm per input unit]
  // (serial: per µm of reference).
  double first_markov = 0.0;    // p1 = h(1) (PDILC: g(1) of the LTI equivalent)
  double markov_at_lead = 0.0;  // h(m) (PDILC: g(m))
  double lead_diag_min = 0.0;   // range of the m-th subdiagonal of Psi P Phi (TDILC: h(m))
  double lead_diag_max = 0.0;
  std::size_t empty_cells = 0;       // PDILC grid cells that no sample of the reference reads
  std::size_t max_cell_samples = 0;  // PDILC: the most samples any one cell holds
  // G is lower-triangular (scalar Q; TDILC with h(1..m-1) = 0, or PDILC with m = 1): its
  // eigenvalues are its diagonal.
  bool triangular = false;
  // A model-based law analysed on the loop it was built for, with a scalar Q (|q| <= 1):
  // G = q (I - L' P') is symmetric with every eigenvalue in (0, q] (norm-optimal) or
  // (-q, q] (adjoint, gamma < 2/||P||^2), strictly inside the unit circle when h(1) != 0 (P' is
  // then invertible). rho < 1 and sigma < 1 hold by that structure even where the computed sigma
  // rounds to 1 (the slowest directions contract by 1 - O(sigma_min(P')^2)).
  bool by_construction = false;

  bool asymptotically_stable = false;  // rho < 1 (or, if rho is unreliable, sigma < 1)
  bool monotonic = false;              // sigma < 1 (or a Toeplitz G with freq_sup < 1)
  // What the numbers mean, in plain words: filled by explain_convergence() (report layer).
  std::string explanation;
  std::string summary() const;  // one line
};

struct ConvergenceReport {
  std::string setup;        // LearningSetup::describe()
  std::size_t samples = 0;  // N
  AxisConvergence axes[2];
  bool asymptotically_stable() const {
    return axes[0].asymptotically_stable && axes[1].asymptotically_stable;
  }
  bool monotonic() const { return axes[0].monotonic && axes[1].monotonic; }
  std::string summary() const;  // a small table and the explanations
};

// One axis (the tuner's inner loop). loop: that axis' linear feedback loop; samples: N (for
// PDILC: the length of the trajectory the setup was resolved for).
AxisConvergence analyze_axis(const AxisLoop& loop, const LearningSetup& setup, int axis,
                             std::size_t samples, const AnalysisOptions& options = {});
ConvergenceReport analyze_convergence(const AxisLoop& x, const AxisLoop& y,
                                      const LearningSetup& setup, std::size_t samples,
                                      const AnalysisOptions& options = {});

}  // namespace pdilc
