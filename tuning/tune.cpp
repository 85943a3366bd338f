#include "pdilc/tuning/tune.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>

#include "pdilc/analysis/converged_prediction.hpp"
#include "pdilc/analysis/sensitivity.hpp"
#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/output_directory.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/io/gnuplot.hpp"
#include "pdilc/io/json_util.hpp"
#include "pdilc/learning/trial.hpp"
#include "pdilc/tuning/reference_laws.hpp"

namespace pdilc {

TuneCandidate baseline_candidate(const Stage& stage) {
  TuneCandidate c;
  for (int a = 0; a < 2; ++a) {
    c.feedback[a] = stage.axis(a).feedback;
    c.learning[a] = stage.axis(a).learning;
  }
  c.architecture = Architecture::parallel;
  c.lead = 1;
  // The paper-compatible reading of "a filter": a zero-phase second-order low-pass at 1 Hz
  // (with Q = none the paper's gains never converge on the paper's stage: literal_candidate).
  c.q_cutoff_hz = 1.0;
  c.q_order = 2;
  return c;
}

TuneCandidate literal_candidate(const Stage& stage) {
  TuneCandidate c = baseline_candidate(stage);
  c.q_cutoff_hz = 0.0;
  return c;
}

namespace {

// reachability_rho for CCILC's joint iteration: rho where it is reliable, else its bound sigma.
double coupled_reachability_rho(const CoupledConvergence& c) {
  if (!c.feedback_stable) return INFINITY;
  return c.rho_reliable ? c.spectral_radius : c.norm2 * (1.0 + c.norm2_rel_accuracy);
}

// Runs `c` until its contour RMS has settled (a relative change below 1e-7 for 20 trials in a
// row) or kVerificationIterations trials: the brute-force check of the learning limit.
constexpr int kVerificationIterations = 20000;
LearningRun verification_run(const Evaluator& ev, const TuneCandidate& c) {
  RunOptions ro;
  ro.keep_first_trial = false;
  double last = -1.0;
  int quiet = 0;
  ro.on_iteration = [&](const IterationRecord& r) {
    if (last >= 0.0 && std::abs(r.rms_contour - last) <= 1e-7 * r.rms_contour)
      ++quiet;
    else
      quiet = 0;
    last = r.rms_contour;
    return quiet < 20;
  };
  return ev.run(c, nullptr, kVerificationIterations, ro);
}

// The candidate with `contact`'s parameter a step beyond its old bound, in the widened space.
TuneCandidate beyond(const ParameterSpace& wider, const TuneCandidate& c,
                     const BoundContact& contact) {
  const ParameterDef& p = wider.get(contact.name);
  double v = contact.bound;
  if (p.scale == Scale::log)
    v *= std::pow(p.upper / p.lower, contact.upper ? 0.02 : -0.02);
  else
    v += (contact.upper ? 0.02 : -0.02) * (p.upper - p.lower);
  TuneCandidate out = c;
  set_candidate_value(out, contact.name, v);
  return out;
}

// Probes each bound the best point touches: one evaluation a step beyond it. Feasible and
// better: the box limits the optimum (returned true, `space` widened there); else the reason
// that stops it is recorded in the contact.
// The probes are independent (each widens its own parameter's bound): one batch on the pool.
bool probe_bounds(const Evaluator& ev, EvaluationPool& pool, ParameterSpace& space,
                  const Evaluation& best, std::vector<BoundContact>& contacts, double factor,
                  bool widen, std::vector<std::string>& widened, Evaluation* best_probe = nullptr) {
  std::vector<TuneCandidate> probes;
  for (const BoundContact& b : contacts) {
    if (physical_bound(b)) continue;
    ParameterSpace wider = space;
    widen_bound(wider, b, factor);
    probes.push_back(beyond(wider, best.candidate, b));
  }
  std::vector<Evaluation> evaluated;
  for (auto& e : pool.evaluate_all(ev, probes)) {
    if (!e) fail("tune: the evaluation beyond a bound of the best point failed");
    evaluated.push_back(std::move(*e));
  }
  bool any = false;
  std::size_t next = 0;
  for (BoundContact& b : contacts) {
    if (physical_bound(b)) {
      b.reason = "a physical limit";
      continue;
    }
    ParameterSpace wider = space;
    const double new_bound = widen_bound(wider, b, factor);
    const Evaluation& pe = evaluated[next++];
    if (!pe.feasible()) {
      b.reason = "beyond it: " + pe.constraints.worst();
    } else if (!(pe.objective < best.objective)) {
      b.reason = "the objective rises beyond it";
    } else if (widen) {
      std::ostringstream os;
      os.precision(4);
      os << b.name << " " << (b.upper ? "upper" : "lower") << " bound " << b.bound << " -> "
         << new_bound;
      widened.push_back(os.str());
      space = wider;
      any = true;
      // The probe is a point of the wider box: the search continues from the best of them.
      if (best_probe && pe.better_than(*best_probe)) *best_probe = pe;
    } else {
      b.reason = "the box limits it: widen it with --free";
    }
  }
  return any;
}

}  // namespace

std::vector<Stage> perturbed_stages(const Stage& stage, const std::vector<double> std_num[2],
                                    const std::vector<double> std_den[2], int count, double sigma,
                                    unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<Stage> out;
  for (int i = 0; i < count; ++i) {
    Stage s = stage;
    for (int a = 0; a < 2; ++a) {
      AxisModel& ax = s.axis(a);
      for (int attempt = 0; attempt < 100; ++attempt) {
        TransferFunction tf = stage.axis(a).plant;
        for (std::size_t k = 0; k < tf.num.size() && k < std_num[a].size(); ++k)
          tf.num[k] += sigma * std_num[a][k] * uni(rng);
        for (std::size_t k = 0; k < tf.den.size() && k < std_den[a].size(); ++k)
          tf.den[k] += sigma * std_den[a][k] * uni(rng);
        if (tf.den.front() != 0.0 && tf.is_stable()) {
          ax.plant = tf;
          break;
        }
      }
    }
    out.push_back(s);
  }
  return out;
}

int TuneOutcome::diverged_at_trial() const {
  if (!verification_diverged()) return 0;
  // The history holds the trials that completed; the next one diverged.
  return tuned_verification.history.empty() ? 1 : tuned_verification.history.back().iteration + 1;
}

std::string TuneOutcome::certification_text() const {
  if (verification_diverged())
    return "NOT certified: the verification run diverged at trial " +
           std::to_string(diverged_at_trial());
  const char* what = coupled ? " (the joint iteration of both axes and the coupling)" : "";
  return std::string(certified_monotonic ? "monotonic convergence certified"
                                         : "monotonic convergence NOT certified") +
         what;
}

std::vector<Stage> tune_plants(const TuneRequest& req) {
  std::vector<Stage> plants{req.stage};
  if (req.settings.robust) {
    require(!req.perturbed.empty(),
            "--robust: no perturbed plants (it needs identified axes with standard deviations: "
            "--axis-x/--axis-y files from `pdilc identify`)");
    plants.insert(plants.end(), req.perturbed.begin(), req.perturbed.end());
  }
  for (const Stage& s : req.stages) {
    // One trajectory, sampled once, and one discrete controller for all of them.
    require(s.ts_s == req.stage.ts_s, "--robust-stages: stage '", s.name, "' has Ts = ", s.ts_s,
            " s, the tuned stage '", req.stage.name, "' Ts = ", req.stage.ts_s,
            " s: expected the same sample time for every stage");
    plants.push_back(s);
  }
  return plants;
}

TuneOutcome run_tune(const TuneRequest& req, const std::atomic<bool>* stop,
                     const std::function<void(const SearchStatus&)>& progress,
                     EvaluationPool* pool) {
  const auto t0 = std::chrono::steady_clock::now();
  req.settings.validate();
  const std::vector<Stage> plants = tune_plants(req);
  ThreadedEvaluationPool threads(req.settings.threads);
  if (!pool) pool = &threads;
  TuneOutcome o;
  // Baseline: the paper's gains in reproduce's configuration, same scenario and budget. Its
  // time tells whether the budget allows the search at all, and its control effort sets the
  // automatic bound on the tuned controller's.
  const TuneCandidate base = baseline_candidate(req.stage);
  TuneSettings settings = req.settings;
  {
    const Evaluator probe(plants, req.trajectory, settings);
    o.baseline = probe.evaluate(base);
  }
  for (int a = 0; a < 2; ++a) {
    const auto& lim = req.stage.axis(a).u_limit;
    if (settings.u_max == "none")
      settings.u_bound[a] = 0.0;
    else if (settings.u_max != "auto")
      settings.u_bound[a] = std::strtod(settings.u_max.c_str(), nullptr);
    else if (lim)
      settings.u_bound[a] = *lim;
    else
      settings.u_bound[a] = settings.u_auto_factor * o.baseline.constraints.u_peak[a];
  }
  const Evaluator ev(plants, req.trajectory, settings);
  o.settings = settings;
  o.baseline = ev.evaluate(base);
  require(o.baseline.seconds < req.settings.max_time_s, "--max-time ", req.settings.max_time_s,
          " s is shorter than one evaluation (", format_number("%.3f", o.baseline.seconds),
          " s for the paper's gains)");
  o.baseline_run = ev.run(base, &o.baseline_setup);
  // Search from the baseline's feedback gains within the free space.
  TuneCandidate start = base;
  start.q_order = req.settings.q_order;
  o.search = run_search(ev, req.space, start, stop, progress, pool);
  if (!o.search.found_feasible)
    fail("tune: none of the ", o.search.evaluations,
         " evaluated points is feasible; the constraint violated most often: ",
         o.search.most_violated.empty() ? std::string("?") : o.search.most_violated,
         "; the least infeasible point violates ", o.search.best.constraints.worst(),
         ". Relax that constraint's margin or widen the bounds (--free)");
  // A box that does not decide the answer: where the optimum touches a bound that no constraint
  // explains, widen it and continue the search from there (a bounded number of rounds).
  o.space = req.space;
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  for (int round = 0; settings.expand_box && round < settings.expand_rounds; ++round) {
    std::vector<BoundContact> contacts = at_bounds(o.space, o.search.best.candidate);
    if (contacts.empty() || (stop && stop->load())) break;
    Evaluation probe = o.search.best;
    if (!probe_bounds(ev, *pool, o.space, o.search.best, contacts, settings.expand_factor, true,
                      o.widened, &probe))
      break;
    o.search.evaluations += static_cast<long>(contacts.size());
    if (probe.better_than(o.search.best)) o.search.best = probe;
    TuneSettings rs = settings;
    rs.max_evals = std::max<long>(20, settings.max_evals / 4);
    rs.max_time_s = std::max(1.0, settings.max_time_s - elapsed());
    const Evaluator rev(plants, req.trajectory, rs);
    const SearchResult r =
        run_refinement(rev, o.space, o.search.best.candidate, stop, progress, pool);
    o.search.evaluations += r.evaluations;
    o.search.feasible_evaluations += r.feasible_evaluations;
    o.search.seconds += r.seconds;
    if (r.best.better_than(o.search.best)) o.search.best = r.best;
  }
  o.at_bounds = at_bounds(o.space, o.search.best.candidate);
  if (!o.at_bounds.empty()) {
    std::vector<std::string> none;
    ParameterSpace probe_space = o.space;
    probe_bounds(ev, *pool, probe_space, o.search.best, o.at_bounds, settings.expand_factor, false,
                 none);
  }
  const TuneCandidate& best = o.search.best.candidate;
  o.tuned_run = ev.run(best, &o.tuned_setup);
  // The converged values: the limits (reached where rho < 1) and, for both, the brute-force
  // run until settled; the literal reading's analysis (Q = none: not reached).
  o.literal = ev.evaluate(literal_candidate(req.stage));
  o.baseline_limit =
      ev.limit(base, std::max(o.baseline.constraints.rho[0], o.baseline.constraints.rho[1]));
  o.tuned_limit =
      ev.limit(best, std::max(o.search.best.constraints.rho[0], o.search.best.constraints.rho[1]));
  o.baseline_verification = verification_run(ev, base);
  o.tuned_verification = verification_run(ev, best);
  for (const auto& h : o.tuned_verification.history) {
    if (h.iteration == 0) o.feedback_only_rms = h.rms_contour;
    if (h.iteration > 0 && h.rms_contour > o.worst_trial_rms)
      o.worst_trial_rms = h.rms_contour, o.worst_trial = h.iteration;
  }
  if (const int n_long = settings.long_run_length(); n_long > settings.iterations) {
    o.baseline_long = ev.run(base, nullptr, n_long);
    o.tuned_long = ev.run(best, nullptr, n_long);
  }
  // Certification with the full (tight) analysis.
  const Stage tuned_stage = ev.stage_with(best);
  AxisLoop loops[2];
  for (int a = 0; a < 2; ++a) {
    AxisModel lin = tuned_stage.axis(a);
    lin.u_limit.reset();
    lin.friction = Friction{};
    loops[a] = AxisLoop::from_axis(lin, tuned_stage.ts_s, Stage::axis_name(a));
  }
  o.certificate = analyze_convergence(loops[0], loops[1], o.tuned_setup, req.trajectory.size());
  o.certified_monotonic = o.certificate.monotonic();
  o.tuned_limit.rho = reachability_rho(o.certificate);
  if (o.tuned_setup.controller == ControllerKind::ccilc) {
    // CCILC couples the axes: only the joint iteration certifies what runs.
    o.coupled =
        analyze_coupled(loops[0], loops[1], o.tuned_setup, make_contour_reference(req.trajectory));
    o.certified_monotonic = o.coupled->monotonic;
    o.tuned_limit.rho = coupled_reachability_rho(*o.coupled);
  }
  if (o.verification_diverged()) o.certified_monotonic = false;
  o.config = make_tuned_config(tuned_stage, req.trajectory, ev.learning_settings(best),
                               o.tuned_setup, o.tuned_run);
  o.config.baseline_rms_contour = o.baseline_run.final_record().rms_contour;
  // The controller a user deploys should carry what the tuned gains converge to, not a table
  // still on its way there: the limit's tables where learning reaches the limit.
  if (o.tuned_limit.reached()) {
    use_limit_tables(o.config, o.tuned_limit.learned, o.tuned_limit.rms_x, o.tuned_limit.rms_y,
                     o.tuned_limit.rms_contour);
    if (o.baseline_limit.reached()) o.config.baseline_rms_contour = o.baseline_limit.rms_contour;
  }
  for (int a = 0; a < 2; ++a) {
    const auto& c = o.certificate.axes[a];
    o.config.certificate[a] = {c.spectral_radius, c.norm2, c.freq_valid ? c.freq_sup : 0.0};
  }
  if (o.coupled)
    o.config.coupled_certificate =
        AxisCertificate{o.coupled->spectral_radius, o.coupled->norm2,
                        o.coupled->freq_valid ? o.coupled->freq_sup : 0.0};
  std::ostringstream notes;
  notes << "pdilc tune, seed " << req.settings.seed << ", " << o.search.evaluations
        << " evaluations, " << to_string(o.search.termination) << "; " << o.certification_text();
  o.config.notes = notes.str();
  try {
    o.references = tune_reference_rows(req, o);
  } catch (const Error& e) {  // a reference is context for the result, never a reason to lose it
    ReferenceRow row;
    row.law = "norm-optimal and adjoint";
    row.note = std::string("not computed: ") + e.what();
    o.references = {row};
  }
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

}  // namespace pdilc
