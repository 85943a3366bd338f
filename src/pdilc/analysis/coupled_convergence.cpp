#include "pdilc/analysis/coupled_convergence.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <iomanip>
#include <sstream>

#include "pdilc/analysis/coupled_iteration.hpp"
#include "pdilc/analysis/frequency_bound.hpp"
#include "pdilc/analysis/spectral_estimates.hpp"
#include "pdilc/base/constants.hpp"
#include "pdilc/base/golden_section.hpp"

namespace pdilc {
namespace {

using cd = std::complex<double>;

std::string num(double v, int precision = 6) {
  std::ostringstream os;
  os << std::setprecision(precision) << v;
  return os.str();
}

// sigma_max of the 2 x 2 matrix q (I - Lmat H) at one frequency, for the gain vector g.
double symbol_norm(double qmag, cd Lx, cd Ly, cd Lc, cd Hx, cd Hy, double gx, double gy) {
  // M = I - (diag(Lx, Ly) + Lc g g^T) diag(Hx, Hy)
  const cd m00 = 1.0 - (Lx + Lc * gx * gx) * Hx, m01 = -(Lc * gx * gy) * Hy;
  const cd m10 = -(Lc * gy * gx) * Hx, m11 = 1.0 - (Ly + Lc * gy * gy) * Hy;
  // Largest eigenvalue of M^H M (Hermitian 2 x 2).
  const double a = std::norm(m00) + std::norm(m10), d = std::norm(m01) + std::norm(m11);
  const cd b = std::conj(m00) * m01 + std::conj(m10) * m11;
  const double lmax = 0.5 * (a + d) + std::sqrt(0.25 * (a - d) * (a - d) + std::norm(b));
  return qmag * std::sqrt(std::max(0.0, lmax));
}

// The contour directions along the trajectory: one gain vector per 1-degree bin.
std::vector<std::pair<double, double>> direction_bins(const CoupledIteration& it) {
  std::vector<int> seen(360, 0);
  std::vector<std::pair<double, double>> dirs;
  const auto& gx = it.gain(0);
  const auto& gy = it.gain(1);
  for (std::size_t k = 0; k < gx.size(); ++k) {
    const double deg = std::atan2(gy[k], gx[k]) * 180.0 / kPi;
    const int bin = static_cast<int>(std::floor(deg + 360.0)) % 360;
    if (!seen[bin]) seen[bin] = 1, dirs.emplace_back(gx[k], gy[k]);
  }
  return dirs;
}

void frozen_direction_bound(CoupledIteration& it, const LearnedSignalLoop ss[2],
                            const LearningSetup& s, const AnalysisOptions& o,
                            CoupledConvergence& r) {
  const double ts = s.step;
  const std::size_t m2 = static_cast<std::size_t>(s.lead) + 2;
  LtiEquivalent lx(ss[0], 1.0, ss[0].spectral_radius(), m2);
  LtiEquivalent ly(ss[1], 1.0, ss[1].spectral_radius(), m2);
  const FrequencyData fx = frequency_grid(lx, o.frequency_points, 1.0 / ts);
  const FrequencyData fy = frequency_grid(ly, o.frequency_points, 1.0 / ts);
  if (fx.theta != fy.theta) return;  // both grids are built the same way for rational H
  const auto dirs = direction_bins(it);
  r.directions = static_cast<int>(dirs.size());
  const LearningCoefficients& cx = it.axis(0).coefficients();
  const LearningCoefficients& cy = it.axis(1).coefficients();
  const LearningCoefficients& cc = it.contour_coefficients();
  const int m = s.lead;
  const auto at = [&](double t, cd Hx, cd Hy, double gx, double gy) {
    return symbol_norm(std::abs(s.q.response(t)), learning_symbol(cx.a, cx.b, m, t),
                       learning_symbol(cy.a, cy.b, m, t), learning_symbol(cc.a, cc.b, m, t), Hx, Hy,
                       gx, gy);
  };
  double best = -1.0;
  std::size_t bi = 0, bd = 0;
  for (std::size_t d = 0; d < dirs.size(); ++d)
    for (std::size_t i = 0; i < fx.theta.size(); ++i) {
      const double f = at(fx.theta[i], fx.H[i], fy.H[i], dirs[d].first, dirs[d].second);
      if (f > best) best = f, bi = i, bd = d;
    }
  if (!std::isfinite(best)) return;
  // Refine between the neighbouring grid frequencies at the worst direction.
  FrequencyResponse hx(ss[0].A, ss[0].B, ss[0].C), hy(ss[1].A, ss[1].B, ss[1].C);
  const double lo = fx.theta[bi > 0 ? bi - 1 : 0];
  const double hi = fx.theta[std::min(bi + 1, fx.theta.size() - 1)];
  const Maximum1d ref = golden_section_max(
      [&](double t) { return at(t, hx(t), hy(t), dirs[bd].first, dirs[bd].second); }, lo, hi);
  double theta = fx.theta[bi];
  if (ref.f > best) best = ref.f, theta = ref.x;
  r.freq_valid = true;
  r.freq_sup = best;
  r.freq_peak_hz = fx.hz(theta);
  r.freq_direction_deg = std::atan2(dirs[bd].second, dirs[bd].first) * 180.0 / kPi;
}

// rho from the 2 x 2 diagonal blocks (scalar Q, lead 1).
double block_rho(const CoupledIteration& it, double q, const double h1[2]) {
  const LearningCoefficients& cx = it.axis(0).coefficients();
  const LearningCoefficients& cy = it.axis(1).coefficients();
  const double ac = it.contour_coefficients().a;
  const auto& gx = it.gain(0);
  const auto& gy = it.gain(1);
  double best = 0.0;
  for (std::size_t i = 0; i + 1 < it.samples(); ++i) {
    const double x = gx[i + 1], y = gy[i + 1];
    const double d00 = q * (1.0 - cx.a * h1[0] - ac * x * x * h1[0]);
    const double d01 = q * (-ac * x * y * h1[1]);
    const double d10 = q * (-ac * y * x * h1[0]);
    const double d11 = q * (1.0 - cy.a * h1[1] - ac * y * y * h1[1]);
    const double tr = 0.5 * (d00 + d11), det = d00 * d11 - d01 * d10;
    const cd disc = std::sqrt(cd(tr * tr - det, 0.0));
    best = std::max({best, std::abs(tr + disc), std::abs(tr - disc)});
  }
  return best;
}

}  // namespace

CoupledConvergence analyze_coupled(const AxisLoop& x, const AxisLoop& y, const LearningSetup& s,
                                   const ContourReference& ref, const AnalysisOptions& o) {
  o.validate();
  CoupledIteration it(x, y, s, ref);
  CoupledConvergence r;
  r.samples = it.samples();
  r.dimension = it.dim();
  r.lead = it.lead();
  r.coupling = to_string(s.coupling);
  r.linearised = it.linearised();
  r.contour_a = s.contour_coeffs.a;
  r.contour_b = s.contour_coeffs.b;
  const LearnedSignalLoop ss[2] = {learned_signal_loop(x, s.architecture),
                                   learned_signal_loop(y, s.architecture)};
  r.feedback_stable = ss[0].spectral_radius() < 1.0 && ss[1].spectral_radius() < 1.0;
  if (r.feedback_stable && o.frequency) frozen_direction_bound(it, ss, s, o, r);
  const LinearMap G = it.as_map();
  const bool small = r.dimension <= o.dense_always;
  Eigen::MatrixXd dense;
  if (r.feedback_stable && small) dense = dense_iteration_matrix(G);
  if (r.feedback_stable && o.norm2) {
    const double tpk = r.freq_valid ? 2.0 * kPi * r.freq_peak_hz * s.step : 0.0;
    const Norm2Estimate ne = estimate_norm2(
        G, dense, small ? std::vector<double>() : lanczos_start(r.dimension, tpk, 2), o);
    r.norm2 = ne.norm2;
    r.norm2_rel_accuracy = ne.rel_accuracy;
    r.norm2_converged = ne.converged;
    r.norm2_applications = ne.applications;
  }
  if (o.spectral_radius) {
    if (s.q.is_scalar() && r.lead == 1) {
      const double h1[2] = {ss[0].impulse_response(2)[1], ss[1].impulse_response(2)[1]};
      r.spectral_radius = block_rho(it, s.q.scalar(), h1);
      r.rho_method = RhoMethod::structure;
      r.rho_reliable = true;
      r.rho_note = "block lower-triangular in time: the 2 x 2 diagonal blocks";
    } else if (r.feedback_stable) {
      const RhoEstimate re =
          estimate_rho(G, dense, small, r.norm2 * (1.0 + r.norm2_rel_accuracy), o);
      r.spectral_radius = re.rho;
      r.rho_method = re.method;
      r.rho_reliable = re.reliable;
      r.rho_note = re.note;
    }
  }
  // An unstable feedback loop can overflow its long simulations: no inf or NaN leaves here.
  if (!std::isfinite(r.spectral_radius))
    r.spectral_radius = 0.0, r.rho_method = RhoMethod::skipped, r.rho_reliable = false;
  for (double* v : {&r.norm2, &r.norm2_rel_accuracy, &r.freq_sup})
    if (!std::isfinite(*v)) *v = 0.0;
  const double sigma_hi = r.norm2 * (1.0 + r.norm2_rel_accuracy);
  r.monotonic = o.norm2 && sigma_hi < 1.0;
  r.asymptotically_stable = r.rho_reliable ? r.spectral_radius < 1.0 : r.monotonic;
  if (!r.feedback_stable) r.asymptotically_stable = r.monotonic = false;

  std::ostringstream os;
  os << "CCILC couples the axes. The per-axis rows analyse each axis' own learning with the "
        "coupling removed: they certify TDILC with these gains, not CCILC. The joint iteration "
        "of both axes ("
     << r.dimension << " values; the " << r.coupling << " coupling gains at the reference"
     << (r.linearised ? ", linearised at e = 0: the e kappa / 2 terms of eq. (12) are dropped" : "")
     << ") has rho = " << num(r.spectral_radius, 9) << " (" << r.rho_note
     << ") and sigma = " << num(r.norm2, 9) << ": "
     << (r.asymptotically_stable
             ? (r.monotonic ? "it converges monotonically" : "it converges, not monotonically")
             : "it does not converge")
     << ". ";
  if (r.freq_valid)
    os << "The frozen-direction bound sup |Q (I - L H)| over " << r.directions
       << " contour directions is " << num(r.freq_sup, 9) << " (at " << num(r.freq_peak_hz, 4)
       << " Hz, gain direction " << num(r.freq_direction_deg, 4)
       << " degrees): exact for a straight contour over a long trial, an indicator where the "
          "gains vary along the contour.";
  r.explanation = os.str();
  return r;
}

std::string CoupledConvergence::summary() const {
  std::ostringstream os;
  os << "coupled (x, y): rho = " << num(spectral_radius, 9) << " (" << to_string(rho_method)
     << "), sigma = " << num(norm2, 9)
     << ", frozen-direction bound = " << (freq_valid ? num(freq_sup, 9) : std::string("n/a"))
     << ": "
     << (asymptotically_stable
             ? (monotonic ? "converges monotonically" : "converges (not monotonically)")
             : "does not converge");
  return os.str();
}

}  // namespace pdilc
