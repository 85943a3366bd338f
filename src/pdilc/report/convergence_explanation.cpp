#include "pdilc/report/convergence_explanation.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <vector>

#include "pdilc/analysis/remedies.hpp"
#include "pdilc/base/text_format.hpp"

namespace pdilc {
namespace {

// The numbers of the analysis itself: Markov parameters, rho, sigma, the frequency bound.
void explain_numbers(std::ostringstream& os, const AxisConvergence& r, const QFilter& Q) {
  const std::string ax = r.axis == 0 ? "x" : "y";
  const bool pd = r.position_domain;
  const int m = r.lead;
  os << ax << ": p1 = h(1) = " << significant(r.first_markov, 4)
     << (pd ? " (LTI equivalent at the nominal master speed)" : "")
     << " µm per unit of learned signal";
  if (m > 1) os << ", h(m) = h(" << m << ") = " << significant(r.markov_at_lead, 4);
  if (pd)
    os << "; the lead diagonal of Psi P Phi (one Markov parameter per node) ranges over ["
       << significant(r.lead_diag_min, 4) << ", " << significant(r.lead_diag_max, 4) << "]";
  os << ". ";
  // Asymptotic stability.
  const bool model_law = r.law != "pd";
  if (model_law) {
    os << "The " << r.law
       << " law's operator L looks at the whole trial (not causal), so G is full";
    if (r.by_construction)
      os << "; on the loop it was built for, with a scalar Q, G is symmetric with every eigenvalue "
            "inside the unit circle (h(1) != 0 makes P' invertible): rho = sigma = "
         << significant(r.spectral_radius, 10)
         << (r.spectral_radius >= 1.0 - 1e-12
                 ? " (1 to rounding: the slowest directions, where |H| is smallest, contract by "
                   "1 - O(sigma_min(P)^2); a strict contraction that double precision does not "
                   "resolve)"
                 : "")
         << ", so the error decreases at every trial (monotonic by construction). ";
    else
      os << ". ";
  }
  if (model_law && r.by_construction) {
    // The structure said it all.
  } else if (r.rho_method == RhoMethod::structure) {
    os << "G is lower-triangular, so its eigenvalues are its diagonal, "
       << (pd ? "q (1 - a d_i) with d_i the lead diagonal at node i" : "q (1 - a h(m) - b h(m-1))")
       << ": rho = " << significant(r.spectral_radius, 8);
    if (pd) os << " (node " << r.rho_node << ")";
    os << ". ";
  } else if (r.rho_method == RhoMethod::bound) {
    os << r.rho_note << " ";
  } else if (r.rho_method != RhoMethod::skipped) {
    os << "rho = " << significant(r.spectral_radius, 8) << " (" << r.rho_note << "). ";
  }
  if (r.rho_method != RhoMethod::skipped) {
    if (r.asymptotically_stable)
      os << "rho < 1: condition (23) holds, the learning converges to the limit of eq. (24)"
         << (Q.is_identity() ? ""
                             : ", whose error is not zero with Q != I (the filter forgets part of "
                               "what is learned)")
         << ". ";
    else if (r.rho_reliable)
      os << "rho >= 1: condition (23) fails and the learned signal diverges; the error may fall "
            "for many trials first, and how fast it then grows is set by sigma and the frequency "
            "bound rather than by rho (a strongly non-normal G). ";
  }
  const bool sign_problem = r.triangular && r.a > 0.0 && r.q_dc == 1.0 && !r.asymptotically_stable;
  if (sign_problem && !pd && r.markov_at_lead < 0.0)
    os << "Because h(" << m << ") < 0 (the plant's right-half-plane zero makes the first response "
       << "to a learned input go the wrong way), |1 - a h(" << m << ")| > 1 for every a > 0: "
       << "condition (23) cannot hold with Q = I and positive learning gains. ";
  if (sign_problem && pd && r.lead_diag_min < 0.0)
    os << "Some lead-diagonal entries are negative (right-half-plane zero: the first response to "
       << "a learned input goes the wrong way), so 1 - a d > 1 there for every a > 0: condition "
       << "(23) cannot hold with Q = I and positive learning gains. ";
  if (pd && r.empty_cells > 0)
    os << r.empty_cells << " grid cells hold no sample of the reference (dx below the master's "
       << "travel per sample): their table values are never applied, so each contributes an "
       << "eigenvalue q to G. ";
  // Monotonic convergence.
  if ((r.norm2_applications > 0 || r.norm2 > 0.0) && !(model_law && r.by_construction)) {
    os << "sigma = ||G||_2 = " << significant(r.norm2, 8);
    if (r.monotonic)
      os << " < 1: ||v_j - v_inf|| shrinks at every trial (monotonic convergence in l2). ";
    else if (r.asymptotically_stable)
      os << " >= 1 although rho < 1: convergence is only asymptotic, and the learning transient "
            "can grow for many trials before it decays. ";
    else
      os << " >= 1. ";
    const double edge = std::max(r.sigma_start_share, r.sigma_end_share);
    if (r.freq_valid && r.norm2 > r.freq_sup * (1.0 + 1e-6) && edge > 0.5) {
      const bool start = r.sigma_start_share >= r.sigma_end_share;
      os << "sigma exceeds the frequency bound because of the trial's " << (start ? "start" : "end")
         << ": " << significant(100.0 * edge, 3) << "% of the worst-case direction lies in the "
         << (start ? "first" : "last") << " 2% of the grid";
      if (pd && r.max_cell_samples > 0)
        os << " (cells the master crosses slowly, at rest or accelerating, hold up to "
           << r.max_cell_samples << " samples: their table values act for a long time)";
      else if (!Q.is_scalar() && !start)
        os << " (the last m samples hold the last updated value, and the low-pass then weighs it "
              "m + 1 times)";
      os << ". ";
    }
  }
  if (r.freq_valid) {
    os << "The frequency bound sup |Q (1 - L H)| = " << significant(r.freq_sup, 8) << " peaks at "
       << significant(r.freq_peak_hz, 4) << " Hz" << (pd ? " (at the nominal master speed)" : "");
    if (std::abs(r.freq_sup - 1.0) <= 1e-9)
      // Typically at 0 Hz in the parallel architecture: the PID's integral action cancels a
      // constant learned signal, so H(1) = 0 and Q(1)(1 - L(1) H(1)) = 1 exactly.
      os << " (= 1 to rounding: at that frequency a trial neither shrinks nor grows the error, so "
            "this bound cannot show monotonic convergence"
         << (r.freq_peak_hz < 1e-6 ? "; at 0 Hz the integral action of the feedback cancels a "
                                     "constant learned signal"
                                   : "")
         << ")";
    else
      os << (r.freq_sup < 1.0 ? " (< 1: monotonic for long trials)"
                              : " (> 1: not monotonic for long trials)");
    if (!r.freq_exact) os << "; it is the LTI equivalent at the nominal speed, approximate here";
    os << ". ";
  }
}

// What could change, one clause each.
std::vector<std::string> remedy_clauses(const AxisConvergence& r, const ConvergenceRemedies& x,
                                        bool integral_action) {
  std::vector<std::string> can;
  const int m = r.lead;
  if (x.forget_rho > 0.0) {
    std::ostringstream c;
    c << "a forgetting factor q < " << significant(x.forget_rho, 8) << " gives rho < 1";
    if (x.forget_bound > 0.0)
      c << ", and q < " << significant(x.forget_bound, 8) << " brings the frequency bound below 1"
        << (r.toeplitz ? " (and sigma with it, G being Toeplitz)" : "");
    c << ", at the price of a converged error that no longer goes to zero (eq. (24) with Q != I)";
    can.push_back(c.str());
  }
  if (x.reversed) {
    std::ostringstream c;
    c << "reversed learning gains (a = " << significant(-r.a, 6) << ", b = " << significant(-r.b, 6)
      << ") give rho = " << significant(x.reversed_rho, 8)
      << (x.reversed_rho < 1.0 ? " < 1" : " >= 1") << " and a frequency bound of "
      << significant(x.reversed_bound, 8) << (x.reversed_bound < 1.0 ? " < 1" : " >= 1");
    can.push_back(c.str());
  }
  {
    std::ostringstream c;
    c << "the " << to_string(x.other_architecture) << " architecture has h(" << m
      << ") = " << significant(x.other_markov_at_lead, 4)
      << (x.other_markov_at_lead * r.markov_at_lead > 0.0
              ? " (the same sign: no help for the sign problem)"
              : " (the opposite sign)");
    can.push_back(c.str());
  }
  if (x.positive_lead > 0) {
    std::ostringstream c;
    c << "a lead m = " << x.positive_lead << " (the first lag with h(m) > 0) gives a frequency "
      << "bound of " << significant(x.positive_lead_bound, 8)
      << (x.positive_lead_bound < 1.0 ? " < 1" : " >= 1") << " (G is then not triangular: h(1.."
      << x.positive_lead - 1 << ") != 0)";
    can.push_back(c.str());
  }
  std::ostringstream c;
  if (x.unit_dc) {
    c << "|H(1)| = " << significant(x.h_dc, 3)
      << (integral_action ? " (the feedback's integral action rejects a constant learned signal)"
                          : "")
      << ", so |1 - L H| = 1 at zero frequency: no Q of unit DC gain (the identity or any "
         "low-pass) can bring the frequency bound below 1, only a DC gain q < 1 can (forget:F, "
         "or a low-pass scaled by it, lowpass:ORDER:HZ:F)";
    if (x.first_above_hz >= 0.0)
      c << "; |1 - L H| first exceeds 1 at " << significant(x.first_above_hz, 4) << " Hz"
        << (integral_action ? " (integral action gives H a phase lead at low frequency)" : "");
  } else if (x.first_above_hz >= 0.0) {
    c << "|1 - L H| first exceeds 1 at " << significant(x.first_above_hz, 4) << " Hz";
    if (!x.best_lowpass.empty())
      c << "; of the zero-phase low-pass filters tried (orders 1, 2, 4; cutoffs 0.1, 0.5 and 2 "
           "times that frequency) the best, "
        << x.best_lowpass << ", gives a frequency bound of " << significant(x.best_lowpass_bound, 8)
        << (x.best_lowpass_bound < 1.0 ? " < 1" : " >= 1: a low-pass Q does not cure it here");
  }
  if (!c.str().empty()) can.push_back(c.str());
  return can;
}

}  // namespace

std::string explain_axis(const AxisConvergence& r, const AxisLoop& loop,
                         const LearningSetup& setup) {
  std::ostringstream os;
  if (!r.feedback_stable) {
    os << (r.axis == 0 ? "x" : "y")
       << ": the feedback loop alone is unstable (largest closed-loop pole |z| = "
       << significant(r.feedback_pole_radius) << "): fix the feedback gains before learning; the "
       << "lifted numbers below describe an exploding trial.";
    return os.str();
  }
  explain_numbers(os, r, setup.q);
  if (r.asymptotically_stable && r.monotonic) return os.str();
  if (r.law != "pd") {
    os << "What could change: "
       << (setup.law.kind == LawKind::norm_optimal ? "a larger weight w" : "a smaller step gamma")
       << " slows the learning where the model and the plant differ; a forgetting factor or a "
          "low-pass Q of unit DC gain bounds what is learned.";
    return os.str();
  }
  const std::vector<std::string> can =
      remedy_clauses(r, find_remedies(r, loop, setup), loop.coeffs.cs > 0.0);
  if (!can.empty()) {
    os << "What could change: ";
    for (std::size_t i = 0; i < can.size(); ++i) os << (i ? "; " : "") << can[i];
    os << ".";
  }
  return os.str();
}

void explain_convergence(ConvergenceReport& report, const AxisLoop& x, const AxisLoop& y,
                         const LearningSetup& setup) {
  report.axes[0].explanation = explain_axis(report.axes[0], x, setup);
  report.axes[1].explanation = explain_axis(report.axes[1], y, setup);
}

}  // namespace pdilc
