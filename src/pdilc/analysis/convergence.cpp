#include "pdilc/analysis/convergence.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>

#include "pdilc/analysis/frequency_bound.hpp"
#include "pdilc/analysis/krylov.hpp"
#include "pdilc/analysis/lifted_operator.hpp"
#include "pdilc/analysis/spectral_estimates.hpp"
#include "pdilc/base/constants.hpp"
#include "pdilc/base/enum_names.hpp"
#include "pdilc/base/error.hpp"

namespace pdilc {
namespace {

std::string num(double v, int precision = 6) {
  std::ostringstream os;
  os << std::setprecision(precision) << v;
  return os.str();
}

std::string axis_label(int axis) { return axis == 0 ? "x" : "y"; }

// One axis' analysis in stages; each stage fills its part of the report.
class AxisAnalysis {
 public:
  AxisAnalysis(const AxisLoop& loop, const LearningSetup& setup, int axis, std::size_t samples,
               const AnalysisOptions& o)
      : loop_(loop),
        setup_(setup),
        o_(o),
        it_(loop, setup, axis, samples),
        map_(as_linear_map(it_)) {
    r_.axis = axis;
  }

  AxisConvergence run() {
    describe();
    frequency();
    dense_if_small();
    norm2();
    spectral_radius();
    sanitise();
    verdicts();
    return r_;
  }

 private:
  // The iteration's shape: sizes, coefficients, Markov parameters, the lead diagonal, whether G
  // is triangular.
  void describe() {
    r_.position_domain = it_.position_domain();
    r_.samples = it_.samples();
    r_.grid_points = it_.grid_points();
    r_.dimension = it_.dim();
    r_.lead = it_.lead();
    const ModelLaw* law = it_.model_law();
    r_.law = law ? law->describe() : "pd";
    r_.a = law ? 0.0 : it_.coefficients().a;
    r_.b = law ? 0.0 : it_.coefficients().b;
    const QFilter& Q = it_.q();
    r_.q_dc = Q.is_scalar() ? Q.scalar() : std::abs(Q.response(0.0));
    m_ = static_cast<std::size_t>(r_.lead);
    ss_ = learned_signal_loop(loop_, setup_.architecture);
    r_.feedback_pole_radius = ss_.spectral_radius();
    r_.feedback_stable = r_.feedback_pole_radius < 1.0;
    h_ = ss_.impulse_response(
        std::max<std::size_t>(std::min<std::size_t>(r_.samples, 4096), m_ + 2));
    diag_ = it_.lead_diagonal();
    r_.lead_diag_min = *std::min_element(diag_.begin(), diag_.end());
    r_.lead_diag_max = *std::max_element(diag_.begin(), diag_.end());
    if (r_.position_domain) {
      // Samples per position cell (the node part of the table).
      const auto& part = it_.parts()[it_.position_part()];
      const std::size_t b = part.inner_begin, e = part.inner_end;
      std::vector<std::size_t> count(e - b, 0);
      for (auto t : it_.sample_entries())
        if (t >= b && t < e) r_.max_cell_samples = std::max(r_.max_cell_samples, ++count[t - b]);
      for (std::size_t i = b; i < std::min(e, part.updated); ++i)
        r_.empty_cells += count[i - b] ? 0 : 1;
    }
    if (law) {
      // L is not causal: G is full. On the loop it was built for, with a scalar Q, symmetric.
      r_.by_construction = Q.is_scalar() && std::abs(Q.scalar()) <= 1.0 && ss_h1_nonzero() &&
                           same_loop(law->model().loop(), loop_) &&
                           law->model().architecture() == setup_.architecture;
    } else if (Q.is_scalar()) {
      if (!r_.position_domain) {
        r_.triangular = true;
        for (std::size_t k = 1; k < m_; ++k) r_.triangular = r_.triangular && h_[k] == 0.0;
      } else {
        r_.triangular = m_ == 1;
      }
    }
    r_.toeplitz = !law && !r_.position_domain && Q.is_scalar() && m_ == 1;
    r_.first_markov = h_.size() > 1 ? h_[1] : 0.0;
    r_.markov_at_lead = h_.size() > m_ ? h_[m_] : 0.0;
  }

  // The frequency-domain bound on the LTI equivalent (PDILC: at the nominal master speed).
  void frequency() {
    if (!r_.feedback_stable || !(o_.frequency || o_.norm2)) return;
    // PDILC: samples per grid step at the nominal master speed.
    const double rate_hz = r_.position_domain ? setup_.grid_rate_hz() : 1.0 / loop_.plant.ts_s;
    const double rsteps = 1.0 / (rate_hz * loop_.plant.ts_s);
    LtiEquivalent lti(ss_, rsteps, r_.feedback_pole_radius, m_ + 2);
    r_.freq_exact = lti.rational();
    const FrequencyData fd = frequency_grid(lti, o_.frequency_points, rate_hz);
    if (r_.position_domain) {
      r_.first_markov = lti.markov(1, h_);
      r_.markov_at_lead = lti.markov(m_, h_);
    }
    const QFilter& Q = it_.q();
    const ModelLaw* law = it_.model_law();
    const LawSymbol symbol =
        law ? LawSymbol([law](double, std::complex<double> H) { return law->symbol(H); })
            : pd_symbol(r_.a, r_.b, r_.lead);
    const FrequencyPeak peak = frequency_peak(
        fd, lti, [&](double t) { return std::abs(Q.response(t)); }, symbol);
    r_.freq_valid = o_.frequency && std::isfinite(peak.sup);
    if (r_.freq_valid) {
      r_.freq_sup = peak.sup;
      r_.freq_peak_rad = peak.theta;
      r_.freq_peak_hz = fd.hz(peak.theta);
    }
    // The band away from DC: the grid's maximum above its edge (refined), and the edge itself
    // (the bound falls away from 1 at DC, so the band's sup is often at its edge).
    const double edge = 2.0 * kPi * o_.band_hz / rate_hz;  // [rad per grid step]
    if (r_.freq_valid && o_.band_hz > 0.0 && edge < kPi) {
      const auto qmag = [&](double t) { return std::abs(Q.response(t)); };
      const FrequencyPeak band = frequency_peak(
          fd, lti, [&](double t) { return t >= edge ? qmag(t) : 0.0; }, symbol);
      const std::complex<double> He = lti(edge);
      const double at_edge = qmag(edge) * std::abs(1.0 - symbol(edge, He) * He);
      r_.band_hz = o_.band_hz;
      r_.band_sup = std::max(band.sup, at_edge);
      r_.band_peak_hz = band.sup >= at_edge ? fd.hz(band.theta) : o_.band_hz;
    }
  }

  void dense_if_small() {
    small_ = r_.dimension <= o_.dense_always;
    if (small_ && (o_.norm2 || (o_.spectral_radius && !r_.triangular)))
      dense_ = dense_iteration_matrix(map_);
  }

  // sigma = ||G||_2 (not for an unstable feedback loop: its lifted matrices explode with N),
  // and where the worst-case direction lives.
  void norm2() {
    if (!o_.norm2 || !r_.feedback_stable) return;
    const std::size_t d = r_.dimension;
    // Lanczos starts near the top singular vector of a Toeplitz section, at the frequency where
    // the bound peaks.
    const Norm2Estimate ne = estimate_norm2(
        map_, small_ ? dense_ : Eigen::MatrixXd(),
        small_ ? std::vector<double>() : lanczos_start(d, r_.freq_valid ? r_.freq_peak_rad : 0.0),
        o_);
    r_.norm2 = ne.norm2;
    r_.norm2_rel_accuracy = ne.rel_accuracy;
    r_.norm2_converged = ne.converged;
    r_.norm2_applications = ne.applications;
    // For an exact Toeplitz section the frequency bound is a rigorous upper bound.
    if (!small_ && r_.toeplitz && r_.freq_valid && r_.freq_sup >= r_.norm2)
      r_.norm2_rel_accuracy = std::min(r_.norm2_rel_accuracy, (r_.freq_sup - r_.norm2) / r_.norm2);
    top_ = ne.top;
    const Eigen::VectorXd& top = ne.top;
    if (o_.keep_norm2_vector) r_.norm2_right.assign(top.data(), top.data() + top.size());
    if (top.size() == static_cast<Eigen::Index>(d) && d >= 4) {
      const Eigen::Index k = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(d) / 50);
      const double total = top.squaredNorm();
      r_.sigma_start_share = top.head(k).squaredNorm() / total;
      r_.sigma_end_share = top.tail(k).squaredNorm() / total;
    }
  }

  // rho: from the diagonal where G is triangular, else Arnoldi (or dense) on G and G^T, which
  // must agree; otherwise it is reported as its upper bound sigma.
  void spectral_radius() {
    if (!o_.spectral_radius) return;
    const std::size_t d = r_.dimension;
    if (r_.triangular) {
      const std::vector<double> g = it_.triangular_diagonal();
      double best = -1.0;
      for (std::size_t i = 0; i < d; ++i)
        if (std::abs(g[i]) > best) best = std::abs(g[i]), r_.rho_node = i;
      r_.spectral_radius = best;
      r_.rho_method = RhoMethod::structure;
      r_.rho_reliable = true;
      r_.rho_note = "lower-triangular: the diagonal";
      return;
    }
    if (!r_.feedback_stable) return;
    if (r_.by_construction && o_.norm2) {
      r_.spectral_radius = r_.norm2;
      r_.rho_method = RhoMethod::symmetric;
      r_.rho_reliable = true;
      r_.rho_note =
          "symmetric (a model-based law on its own model, scalar Q): rho = sigma; every "
          "eigenvalue is inside the unit circle because h(1) != 0";
      return;
    }
    double sigma_hi = r_.norm2 * (1.0 + r_.norm2_rel_accuracy);
    const bool long_trial = !small_ && d > o_.rho_arnoldi_dimension;
    if (long_trial && !o_.norm2) {
      // sigma was not asked for, but on a long trial it is the cheap way to rho (O(N), a few tens
      // of applications, against Arnoldi's hundreds with a basis of 100 vectors of N).
      const Norm2Estimate ne = estimate_norm2(map_, Eigen::MatrixXd(), lanczos_start(d, 0.0), o_);
      sigma_hi = ne.norm2 * (1.0 + ne.rel_accuracy);
      top_ = ne.top;
    }
    if (long_trial && sigma_hi < 1.0) {
      sigma_bound_ = true;
      r_.spectral_radius = sigma_hi;
      r_.rho_method = RhoMethod::bound;
      r_.rho_reliable = false;
      r_.rho_note = long_trial_note(d, sigma_hi);
      return;
    }
    ArnoldiStarts starts;
    if (o_.rho_warm_start && top_.size() == static_cast<Eigen::Index>(d)) {
      starts.right = top_;
      starts.left.resize(top_.size());
      map_.apply(top_.data(), starts.left.data());
    }
    if (long_trial)
      starts.max_applications =
          std::max(1, static_cast<int>(o_.rho_max_applications *
                                       (static_cast<double>(o_.rho_arnoldi_dimension) / d)));
    const RhoEstimate re = estimate_rho(map_, dense_, small_, sigma_hi, o_, starts);
    r_.spectral_radius = re.rho;
    r_.rho_method = re.method;
    r_.rho_reliable = re.reliable;
    r_.rho_note = re.note;
    r_.rho_applications = re.applications;
  }

  // An unstable feedback loop can overflow its long simulations: no inf or NaN leaves here.
  void sanitise() {
    for (double* v : {&r_.spectral_radius, &r_.norm2, &r_.norm2_rel_accuracy, &r_.first_markov,
                      &r_.markov_at_lead, &r_.lead_diag_min, &r_.lead_diag_max,
                      &r_.sigma_start_share, &r_.sigma_end_share}) {
      if (!std::isfinite(*v)) {
        *v = 0.0;
        if (v == &r_.spectral_radius) r_.rho_method = RhoMethod::skipped, r_.rho_reliable = false;
      }
    }
  }

  void verdicts() {
    const double sigma_hi = r_.norm2 * (1.0 + r_.norm2_rel_accuracy);
    if (o_.norm2)
      r_.monotonic = sigma_hi < 1.0;
    else
      r_.monotonic = r_.toeplitz && r_.freq_valid && r_.freq_sup < 1.0;
    if (o_.spectral_radius)
      r_.asymptotically_stable = r_.rho_reliable ? r_.spectral_radius < 1.0
                                                 : (o_.norm2 && sigma_hi < 1.0) ||
                                                       (sigma_bound_ && r_.spectral_radius < 1.0);
    else
      r_.asymptotically_stable = r_.monotonic;
    if (r_.by_construction) r_.asymptotically_stable = r_.monotonic = true;
    if (!r_.feedback_stable) r_.asymptotically_stable = r_.monotonic = false;
  }

  // What is known of rho for a long trial whose sigma is below 1, and why no eigenvalue is
  // computed.
  std::string long_trial_note(std::size_t d, double sigma_hi) const {
    std::ostringstream os;
    os << "G is not triangular and its dimension " << d << " exceeds " << o_.rho_arnoldi_dimension
       << ": its largest eigenvalues crowd together as the trial grows (Arnoldi would need more "
          "applications than the budget, at O(N) each) and a non-normal G's eigenvalues are "
          "sensitive to rounding. None is needed: every eigenvalue lies within sigma, so rho <= "
          "sigma (1 + its stated accuracy) = "
       << num(sigma_hi, 8)
       << " < 1. For a trial this long rho governs only the late iterations; what the trials in "
          "practice see is sigma per trial and, where the loop is LTI, the frequency bound.";
    return os.str();
  }

  bool ss_h1_nonzero() const { return h_.size() > 1 && h_[1] != 0.0; }

  const AxisLoop& loop_;
  const LearningSetup& setup_;
  const AnalysisOptions& o_;
  LiftedIteration it_;
  LinearMap map_;  // it_ as a map
  AxisConvergence r_;
  std::size_t m_ = 1;
  LearnedSignalLoop ss_;
  std::vector<double> h_, diag_;
  bool small_ = false;
  Eigen::MatrixXd dense_;
  bool sigma_bound_ = false;  // rho is the long-trial bound sigma < 1 (computed even without norm2)
  Eigen::VectorXd top_;  // sigma's top right singular vector (Lanczos), for Arnoldi's warm start
};

}  // namespace

void AnalysisOptions::validate() const {
  require(std::isfinite(norm2_tolerance) && norm2_tolerance > 0.0 && norm2_tolerance < 1.0,
          "analysis options: norm2_tolerance = ", norm2_tolerance, ": expected 0 < tol < 1");
  require(norm2_max_applications >= 1,
          "analysis options: norm2_max_applications = ", norm2_max_applications, ": expected >= 1");
  require(lanczos_basis >= 4, "analysis options: lanczos_basis = ", lanczos_basis,
          ": expected >= 4");
  require(lanczos_keep >= 1 && lanczos_keep <= lanczos_basis - 2,
          "analysis options: lanczos_keep = ", lanczos_keep, ": expected 1 .. lanczos_basis - 2");
  require(std::isfinite(rho_tolerance) && rho_tolerance > 0.0 && rho_tolerance < 1.0,
          "analysis options: rho_tolerance = ", rho_tolerance, ": expected 0 < tol < 1");
  require(rho_max_applications >= 1,
          "analysis options: rho_max_applications = ", rho_max_applications, ": expected >= 1");
  require(std::isfinite(rho_agreement) && rho_agreement > 0.0,
          "analysis options: rho_agreement = ", rho_agreement, ": expected > 0");
  require(frequency_points >= 16, "analysis options: frequency_points = ", frequency_points,
          ": expected >= 16");
  require(std::isfinite(band_hz) && band_hz >= 0.0, "analysis options: band_hz = ", band_hz,
          ": expected >= 0 Hz");
}

const char* to_string(RhoMethod m) {
  static constexpr EnumName<RhoMethod> kNames[] = {
      {RhoMethod::structure, "structure"}, {RhoMethod::symmetric, "symmetric"},
      {RhoMethod::arnoldi, "arnoldi"},     {RhoMethod::dense, "dense"},
      {RhoMethod::bound, "bound"},         {RhoMethod::skipped, "skipped"}};
  return enum_name(kNames, m);
}

AxisConvergence analyze_axis(const AxisLoop& loop, const LearningSetup& setup, int axis,
                             std::size_t samples, const AnalysisOptions& o) {
  o.validate();
  return AxisAnalysis(loop, setup, axis, samples, o).run();
}

std::string AxisConvergence::summary() const {
  std::ostringstream os;
  os << axis_label(axis) << ": rho = " << num(spectral_radius, 8) << " (" << to_string(rho_method)
     << "), sigma = " << num(norm2, 8)
     << ", freq bound = " << (freq_valid ? num(freq_sup, 8) : std::string("n/a"))
     << ", p1 = " << num(first_markov, 4) << ": "
     << (asymptotically_stable
             ? (monotonic ? "converges monotonically" : "converges (not monotonically)")
             : "does not converge");
  return os.str();
}

ConvergenceReport analyze_convergence(const AxisLoop& x, const AxisLoop& y,
                                      const LearningSetup& setup, std::size_t samples,
                                      const AnalysisOptions& o) {
  ConvergenceReport rep;
  rep.setup = setup.describe();
  rep.samples = samples;
  rep.axes[0] = analyze_axis(x, setup, 0, samples, o);
  rep.axes[1] = analyze_axis(y, setup, 1, samples, o);
  return rep;
}

std::string ConvergenceReport::summary() const {
  std::ostringstream os;
  os << setup << "; N = " << samples << " samples\n";
  os << std::left << std::setw(5) << "axis" << std::setw(14) << "p1" << std::setw(14) << "rho"
     << std::setw(11) << "method" << std::setw(14) << "sigma" << std::setw(14) << "freq bound"
     << std::setw(11) << "peak [Hz]" << std::setw(6) << "AS"
     << "monotonic\n";
  for (const auto& a : axes) {
    os << std::left << std::setw(5) << axis_label(a.axis) << std::setw(14) << num(a.first_markov, 5)
       << std::setw(14) << num(a.spectral_radius, 9) << std::setw(11) << to_string(a.rho_method)
       << std::setw(14) << num(a.norm2, 9) << std::setw(14)
       << (a.freq_valid ? num(a.freq_sup, 9) : "n/a") << std::setw(11)
       << (a.freq_valid ? num(a.freq_peak_hz, 4) : "n/a") << std::setw(6)
       << (a.asymptotically_stable ? "yes" : "no") << (a.monotonic ? "yes" : "no") << "\n";
  }
  for (const auto& a : axes)
    if (!a.explanation.empty()) os << "\n" << a.explanation << "\n";
  return os.str();
}

}  // namespace pdilc
