#include "pdilc/tuning/evaluator.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "pdilc/analysis/convergence.hpp"
#include "pdilc/analysis/noise_response.hpp"
#include "pdilc/analysis/sensitivity.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/size_limits.hpp"
#include "pdilc/learning/learning_limit.hpp"

namespace pdilc {

std::vector<std::string> ConstraintValues::names() {
  return {"x feedback stable, Ms <= max",
          "y feedback stable, Ms <= max",
          "x rho < 1 (eq. (23))",
          "y rho < 1 (eq. (23))",
          "x monotonic convergence",
          "y monotonic convergence",
          "x control effort within its bound",
          "y control effort within its bound",
          "transient within --max-transient"};
}

bool ConstraintValues::feasible() const {
  for (double v : g)
    if (v > 0.0) return false;
  return !g.empty();
}

double ConstraintValues::violation() const {
  double s = 0.0;
  for (double v : g) s += std::max(0.0, v);
  return s;
}

std::string ConstraintValues::worst() const {
  std::size_t w = 0;
  for (std::size_t i = 1; i < g.size(); ++i)
    if (g[i] > g[w]) w = i;
  std::ostringstream os;
  os.precision(5);
  os << names()[w] << " (violated by " << g[w] << ")";
  return os.str();
}

bool Evaluation::better_than(const Evaluation& o) const {
  const bool f = feasible(), of = o.feasible();
  if (f != of) return f;
  if (f) return objective < o.objective;
  const double v = constraints.violation(), ov = o.constraints.violation();
  if (v != ov) return v < ov;
  return objective < o.objective;
}

Evaluator::Evaluator(std::vector<Stage> plants, const Trajectory& trajectory,
                     const TuneSettings& settings)
    : plants_(std::move(plants)), trajectory_(trajectory), settings_(settings) {
  settings.validate();
  require(!plants_.empty(), "tune: no plant to evaluate");
  weights_ = contour_noise_weights(trajectory_);
  for (const auto& p : plants_)
    for (int a = 0; a < 2; ++a) {
      AxisModel lin = p.axis(a);
      lin.u_limit.reset();
      lin.friction = Friction{};
      loops_[a].push_back(AxisLoop::from_axis(lin, p.ts_s, Stage::axis_name(a)));
    }
}

Stage Evaluator::stage_with(const TuneCandidate& c, std::size_t plant) const {
  Stage s = plants_.at(plant);
  for (int a = 0; a < 2; ++a) {
    s.axis(a).feedback = c.feedback[a];
    s.axis(a).learning = c.learning[a];
  }
  return s;
}

LearningSettings Evaluator::learning_settings(const TuneCandidate& c) const {
  LearningSettings ls;
  ls.controller = settings_.controller;
  ls.architecture = c.architecture;
  ls.lead = c.lead;
  ls.q = c.q_spec();
  ls.iterations = settings_.iterations;
  ls.dx_um = c.dx_um;
  ls.ends = settings_.ends;
  ls.index = settings_.index;
  ls.gains_x = c.learning[0];
  ls.gains_y = c.learning[1];
  if (ls.controller == ControllerKind::ccilc) ls.gains_contour = c.contour;
  return ls;
}

LearningRun Evaluator::run(const TuneCandidate& c, LearningSetup* setup_out, int iterations,
                           const RunOptions& options) const {
  const Stage st = stage_with(c);
  LearningSettings ls = learning_settings(c);
  if (iterations > 0) ls.iterations = iterations;
  const LearningSetup setup = resolve_learning(st, trajectory_, ls);
  const TrialRunner runner(st, trajectory_, Integrator::exact);
  if (setup_out) *setup_out = setup;
  return run_learning(runner, setup, options);
}

LearningLimit Evaluator::limit(const TuneCandidate& c, double rho) const {
  Stage quiet = stage_with(c);  // the limit is of the noise-free iteration
  for (int a = 0; a < 2; ++a) quiet.axis(a).measurement = Measurement{};
  const LearningSetup setup = resolve_learning(quiet, trajectory_, learning_settings(c));
  LearningStep step(TrialRunner(quiet, trajectory_, Integrator::exact), setup);
  LearningLimit lim = converged_limit(step);
  lim.rho = rho;
  return lim;
}

double Evaluator::transient_ratio(const TuneCandidate& c, std::size_t plant,
                                  const LearningSetup& setup, double limit_rms) const {
  Stage quiet = stage_with(c, plant);
  for (int a = 0; a < 2; ++a) quiet.axis(a).measurement = Measurement{};
  RunOptions ro;
  ro.keep_first_trial = false;
  double first = -1.0, worst = 0.0;
  const double stop_above = settings_.max_transient;
  // Until the error is within 1 % of the limit, or the worst trial already breaks the bound.
  ro.on_iteration = [&](const IterationRecord& r) {
    if (first < 0.0) first = r.rms_contour;
    worst = std::max(worst, r.rms_contour);
    if (first > 0.0 && worst > stop_above * first) return false;
    return !(r.iteration > 0 && r.rms_contour <= 1.01 * limit_rms);
  };
  LearningSetup s = setup;
  s.iterations = kTransientIterations;
  const LearningRun run = run_learning(TrialRunner(quiet, trajectory_, Integrator::exact), s, ro);
  if (run.status != RunStatus::completed || !(first > 0.0)) return 1e3;
  return worst / first;
}

Evaluation Evaluator::evaluate(const TuneCandidate& c) const {
  const auto t0 = std::chrono::steady_clock::now();
  Evaluation ev;
  ev.candidate = c;
  ConstraintValues& k = ev.constraints;
  const TuneSettings& S = settings_;
  const std::size_t n = trajectory_.size();
  double worst_objective = 0.0;
  k.g.assign(ConstraintValues::kCount, -1.0);
  k.stable[0] = k.stable[1] = true;
  bool all_stable = true;
  for (std::size_t p = 0; p < plants_.size(); ++p) {
    AxisLoop loops[2];
    for (int a = 0; a < 2; ++a) {
      loops[a] = loops_[a][p].with_pid(c.feedback[a]);
      const auto stab = check_stability(loops[a]);
      k.stable[a] = k.stable[a] && stab.stable;
      k.pole_radius[a] = std::max(k.pole_radius[a], stab.max_pole_modulus);
      if (!stab.stable) {
        all_stable = false;
        // Finite and growing with the distance outside the unit circle, so that a local
        // optimiser is led back.
        k.g[a] = std::max(k.g[a], 10.0 + 100.0 * (stab.max_pole_modulus - 1.0));
        continue;
      }
      const auto sp = sensitivity_peak(loops[a]);
      k.ms[a] = std::max(k.ms[a], sp.ms);
      k.g[a] = std::max(k.g[a], std::isfinite(sp.ms) ? sp.ms - S.ms_max : 1e3);
    }
    if (!all_stable) break;
    // Learning setup for this candidate (validates Q, lead, Δx against the trajectory).
    LearningSetup setup;
    try {
      setup = resolve_learning(stage_with(c, p), trajectory_, learning_settings(c));
    } catch (const Error&) {
      // e.g. a Q cutoff above the grid's Nyquist frequency: an infeasible region, not a crash.
      for (int a = 0; a < 2; ++a) k.g[2 + a] = k.g[4 + a] = 1.0;
      all_stable = false;
      break;
    }
    AnalysisOptions ao;
    // rho by Arnoldi costs ~1 s at this size; where G is not triangular the inner loop uses its
    // upper bound sigma instead (the monotonic constraint needs sigma < 1 anyway, and
    // sigma < 1 implies rho < 1). The final point is certified with the full analysis.
    // With --require rho, rho is the constraint itself: Arnoldi wherever G is not triangular
    // (a looser tolerance than the certification's: the final point is certified again).
    const bool triangular = setup.q.is_scalar() && setup.lead == 1;
    const bool need_rho = S.requirement == Requirement::rho;
    ao.spectral_radius = triangular || need_rho;
    ao.rho_tolerance = 1e-7;
    ao.rho_max_applications = 800;
    ao.norm2_tolerance = 1e-5;
    ao.norm2_max_applications = 120;
    ao.band_hz = S.monotonic_band_hz;
    double plant_rho[2] = {0.0, 0.0};
    for (int a = 0; a < 2; ++a) {
      const AxisConvergence conv = analyze_axis(loops[a], setup, a, n, ao);
      double mono = std::isfinite(conv.norm2) ? conv.norm2 * (1.0 + conv.norm2_rel_accuracy) : 10.0;
      const bool rho_known = triangular || (need_rho && conv.rho_method != RhoMethod::bound &&
                                            conv.rho_method != RhoMethod::skipped);
      const double rho_value = rho_known ? conv.spectral_radius : mono;
      const double rho = std::isfinite(rho_value) ? rho_value : 10.0;
      if (conv.toeplitz && conv.freq_valid && std::isfinite(conv.freq_sup))
        mono = std::min(mono, conv.freq_sup);
      plant_rho[a] = rho;
      k.rho[a] = std::max(k.rho[a], rho);
      k.norm2[a] = std::max(k.norm2[a], conv.norm2);
      k.freq_sup[a] = std::max(k.freq_sup[a], conv.freq_valid ? conv.freq_sup : 0.0);
      k.monotonic[a] = std::max(k.monotonic[a], mono);
      k.g[2 + a] = std::max(k.g[2 + a], rho - (1.0 - S.rho_margin));
      if (S.requirement == Requirement::monotonic) {
        // The margin, met by sigma itself (at this N), or, on a trial longer than
        // monotonic_band_above samples, by the band away from DC with sigma < 1 (independent of
        // N: with integral action sigma tends to 1 as the trial grows, the band's bound does
        // not). Shorter trials keep the margin on sigma alone, which they can meet. On a long trial
        // 1 - sigma is small (4.7e-4 at 60 001 samples for the paper's gains), below the accuracy
        // the budgeted Lanczos above states, so the band's branch takes sigma's Ritz value (a lower
        // bound; the Toeplitz bound where it is exact); the tuned point is certified by the full
        // analysis with its stated accuracy.
        const double on_sigma = mono - (1.0 - S.monotonic_margin);
        const bool band = S.monotonic_band_hz > 0.0 && n > S.monotonic_band_above &&
                          conv.freq_valid && conv.band_hz > 0.0;
        const double ritz = std::isfinite(conv.norm2) ? std::min(conv.norm2, mono) : 10.0;
        const double g =
            band ? std::min(on_sigma,
                            std::max(ritz - 1.0, conv.band_sup - (1.0 - S.monotonic_margin)))
                 : on_sigma;
        k.g[4 + a] = std::max(k.g[4 + a], g);
      }
    }
    const Stage st = stage_with(c, p);
    double objective = penalty_;
    double peak[2] = {0.0, 0.0};
    if (S.objective.kind == ObjectiveKind::converged) {
      // The learning limit, where learning reaches it (rho < 1 on both axes of this plant);
      // a fixed point learning never reaches is never an objective value: the penalty.
      const double rho_p = std::max(plant_rho[0], plant_rho[1]);
      if (rho_p < 1.0) {
        Stage quiet = st;  // the limit is of the noise-free iteration
        for (int a = 0; a < 2; ++a) quiet.axis(a).measurement = Measurement{};
        LearningStep step(TrialRunner(quiet, trajectory_, Integrator::exact), setup);
        LimitOptions lo;
        lo.keep_trial = false;
        const LearningLimit lim = converged_limit(step, lo);
        ev.simulated = true;
        ev.trial_maps += lim.trial_maps;
        if (lim.solved) {
          // With measurement noise: the expected RMS, the limit's and the noise's response
          // (uncorrelated) in quadrature; a response that does not settle is the penalty.
          double var[2] = {0.0, 0.0};
          bool bounded = true;
          for (int a = 0; a < 2; ++a) {
            const double sigma =
                std::max(effective_noise_um(st.axis(a).measurement), S.objective_noise_um[a]);
            if (!(sigma > 0.0)) continue;
            const NoiseResponse nr = noise_response(loops[a], setup, a, sigma);
            bounded = bounded && nr.bounded;
            var[a] = nr.variance_um2();
          }
          const double noise_c = std::sqrt(weights_.wx * var[0] + weights_.wy * var[1]);
          const double expected = std::hypot(lim.rms_contour, noise_c);
          objective = bounded
                          ? expected + S.weight_axes * (std::hypot(lim.rms_x, std::sqrt(var[0])) +
                                                        std::hypot(lim.rms_y, std::sqrt(var[1])))
                          : penalty_;
          if (p == 0) {
            ev.rms_x = lim.rms_x, ev.rms_y = lim.rms_y, ev.rms_contour = lim.rms_contour;
            ev.noise_contour = noise_c;
            ev.expected_contour = expected;
            ev.limit_reached = true;
          }
          if (S.max_transient > 0.0) {
            const double ratio = transient_ratio(c, p, setup, lim.rms_contour);
            k.transient = std::max(k.transient, ratio);
            k.g[8] = std::max(k.g[8], (ratio - S.max_transient) / S.max_transient);
          }
          objective = std::min(objective, penalty_);
          for (int a = 0; a < 2; ++a) peak[a] = lim.u_peak[a];
        } else {
          ev.diverged = true;
        }
      }
    } else {
      // J learning iterations on the scenario.
      const TrialRunner runner(st, trajectory_, Integrator::exact);
      RunOptions ro;
      ro.contour_each_iteration = S.weight_speed > 0.0 || S.objective.kind == ObjectiveKind::mean;
      ro.keep_first_trial = false;
      const LearningRun run = run_learning(runner, setup, ro);
      ev.simulated = true;
      if (run.status == RunStatus::completed) {
        const auto& f = run.final_record();
        // mean:J: the mean over the iterations 1..J of the contour (and axes) RMS.
        double cx = f.rms_contour, xx = f.rms_x, yy = f.rms_y;
        if (S.objective.kind == ObjectiveKind::mean) {
          cx = xx = yy = 0.0;
          std::size_t count = 0;
          for (const auto& h : run.history) {
            if (h.iteration < 1) continue;
            cx += h.rms_contour, xx += h.rms_x, yy += h.rms_y, ++count;
          }
          if (count > 0) cx /= count, xx /= count, yy /= count;
        }
        objective = cx + S.weight_axes * (xx + yy);
        if (S.weight_speed > 0.0) {
          double mean = 0.0;
          for (const auto& h : run.history) mean += h.rms_contour;
          objective += S.weight_speed * mean / static_cast<double>(run.history.size());
        }
        if (p == 0) ev.rms_x = f.rms_x, ev.rms_y = f.rms_y, ev.rms_contour = f.rms_contour;
        objective = std::min(objective, penalty_);
      } else {
        ev.diverged = true;
      }
      for (int a = 0; a < 2; ++a)
        for (double u : (a == 0 ? run.last.x.u : run.last.y.u))
          peak[a] = std::max(peak[a], std::abs(u));
    }
    worst_objective = std::max(worst_objective, std::isfinite(objective) ? objective : penalty_);
    for (int a = 0; a < 2; ++a) {
      k.u_peak[a] = std::max(k.u_peak[a], peak[a]);
      if (S.u_bound[a] > 0.0)
        k.g[6 + a] = std::max(k.g[6 + a], peak[a] / S.u_bound[a] - (1.0 - S.u_margin));
    }
  }
  ev.objective = all_stable ? worst_objective : penalty_;
  for (double& v : k.g)
    if (!std::isfinite(v)) v = 1e3;
  ev.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ev;
}

}  // namespace pdilc
