#include "pdilc/tuning/evaluator.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "pdilc/analysis/convergence.hpp"
#include "pdilc/analysis/sensitivity.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/size_limits.hpp"
#include "pdilc/learning/learning_limit.hpp"

namespace pdilc {

void TuneSettings::validate() const {
  require(controller != ControllerKind::fb,
          "tune: --controller fb has nothing to learn: expected tdilc or pdilc");
  require(iterations >= 1 && iterations <= LearningSettings::kMaxIterations, "--iterations ",
          iterations, ": expected 1..", LearningSettings::kMaxIterations);
  require(long_run_iterations >= -1 && long_run_iterations <= LearningSettings::kMaxIterations,
          "--long-run ", long_run_iterations,
          ": expected -1 (10 x --iterations), 0 (none) or a number of iterations up to ",
          LearningSettings::kMaxIterations);
  require(std::isfinite(weight_axes) && weight_axes >= 0.0, "--weight-axes ", weight_axes,
          ": expected >= 0");
  require(std::isfinite(weight_speed) && weight_speed >= 0.0, "--weight-speed ", weight_speed,
          ": expected >= 0");
  require(std::isfinite(ms_max) && ms_max > 1.0, "--ms-max ", ms_max,
          ": expected > 1 (|S| >= 1 somewhere for any loop)");
  for (double m : {rho_margin, monotonic_margin, u_margin})
    require(std::isfinite(m) && m >= 0.0 && m < 1.0, "constraint margin ", m,
            ": expected 0 <= margin < 1");
  require(!architectures.empty(), "--architectures: expected at least one of parallel, serial");
  require(!leads.empty(), "--leads: expected at least one lead");
  for (int m : leads) require(m >= 1, "--leads: lead ", m, ": expected >= 1");
  require(q_order >= 1 && q_order <= 8, "--q-order ", q_order, ": expected 1..8");
  // Upper bounds: the global points are held in memory, the perturbed plants copied.
  require(global_points >= 1 && global_points <= 1000000, "--global-points ", global_points,
          ": expected 1..1000000");
  require(local_starts >= 0, "--local-starts ", local_starts, ": expected >= 0");
  require(max_evals >= 1, "--max-evals ", max_evals, ": expected >= 1");
  require(std::isfinite(max_time_s) && max_time_s > 0.0, "--max-time ", max_time_s,
          ": expected > 0 [s]");
  require_thread_count(threads);
  require(u_max == "auto" || u_max == "none" || std::strtod(u_max.c_str(), nullptr) > 0.0,
          "--u-max ", u_max, ": expected auto, none or a bound > 0 [input units]");
  require(std::isfinite(u_auto_factor) && u_auto_factor > 0.0, "--u-auto-factor ", u_auto_factor,
          ": expected > 0");
  require(robust_plants >= 1 && robust_plants <= 1000, "--robust-plants ", robust_plants,
          ": expected 1..1000");
  require(std::isfinite(robust_sigma) && robust_sigma > 0.0, "--robust-sigma ", robust_sigma,
          ": expected > 0");
}

std::vector<std::string> ConstraintValues::names() {
  return {"x feedback stable, Ms <= max",
          "y feedback stable, Ms <= max",
          "x rho < 1 (eq. (23))",
          "y rho < 1 (eq. (23))",
          "x monotonic convergence",
          "y monotonic convergence",
          "x control effort within its bound",
          "y control effort within its bound"};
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

Evaluation Evaluator::evaluate(const TuneCandidate& c) const {
  const auto t0 = std::chrono::steady_clock::now();
  Evaluation ev;
  ev.candidate = c;
  ConstraintValues& k = ev.constraints;
  const TuneSettings& S = settings_;
  const std::size_t n = trajectory_.size();
  double worst_objective = 0.0;
  k.g.assign(8, -1.0);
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
    const bool triangular = setup.q.is_scalar() && setup.lead == 1;
    ao.spectral_radius = triangular;
    ao.norm2_tolerance = 1e-5;
    ao.norm2_max_applications = 120;
    double plant_rho[2] = {0.0, 0.0};
    for (int a = 0; a < 2; ++a) {
      const AxisConvergence conv = analyze_axis(loops[a], setup, a, n, ao);
      double mono = std::isfinite(conv.norm2) ? conv.norm2 * (1.0 + conv.norm2_rel_accuracy) : 10.0;
      const double rho_value = triangular ? conv.spectral_radius : mono;
      const double rho = std::isfinite(rho_value) ? rho_value : 10.0;
      if (conv.toeplitz && conv.freq_valid && std::isfinite(conv.freq_sup))
        mono = std::min(mono, conv.freq_sup);
      plant_rho[a] = rho;
      k.rho[a] = std::max(k.rho[a], rho);
      k.norm2[a] = std::max(k.norm2[a], conv.norm2);
      k.freq_sup[a] = std::max(k.freq_sup[a], conv.freq_valid ? conv.freq_sup : 0.0);
      k.monotonic[a] = std::max(k.monotonic[a], mono);
      k.g[2 + a] = std::max(k.g[2 + a], rho - (1.0 - S.rho_margin));
      k.g[4 + a] = std::max(k.g[4 + a], mono - (1.0 - S.monotonic_margin));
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
          objective = lim.rms_contour + S.weight_axes * (lim.rms_x + lim.rms_y);
          if (p == 0) {
            ev.rms_x = lim.rms_x, ev.rms_y = lim.rms_y, ev.rms_contour = lim.rms_contour;
            ev.limit_reached = true;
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
