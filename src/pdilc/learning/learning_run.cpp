#include "pdilc/learning/learning_run.hpp"

#include <cmath>
#include <memory>
#include <sstream>

#include "pdilc/base/error.hpp"
#include "pdilc/base/text_format.hpp"

namespace pdilc {

std::vector<double> markov_parameters(const AxisLoop& loop, Architecture arch, int count) {
  const auto h =
      learned_signal_loop(loop, arch).impulse_response(static_cast<std::size_t>(count) + 1);
  return std::vector<double>(h.begin() + 1, h.end());
}

std::optional<int> LearningRun::iterations_to_converge(double fraction) const {
  if (status != RunStatus::completed) return std::nullopt;
  if (history.empty()) return 0;
  const double final_value = history.back().rms_contour;
  int last_outside = -1;
  for (const auto& r : history)
    if (std::abs(r.rms_contour - final_value) > fraction * std::abs(final_value))
      last_outside = r.iteration;
  return last_outside + 1;
}

std::string LearningRun::summary() const {
  std::ostringstream os;
  os.precision(4);
  const auto& f = history.back();
  os << (status == RunStatus::completed ? "completed" : "DIVERGED") << " after " << f.iteration
     << " learning iterations: RMS x " << f.rms_x << " µm, y " << f.rms_y << " µm, contour "
     << f.rms_contour << " µm";
  if (!message.empty()) os << "; " << message;
  return os.str();
}

namespace {

bool finite_record(const IterationRecord& r) {
  return std::isfinite(r.rms_x) && std::isfinite(r.rms_y) && std::isfinite(r.rms_contour);
}

std::string divergence_cause(const TrialRunner& runner, const LearningSetup& s) {
  std::ostringstream os;
  os.precision(4);
  if (s.model_law[0])
    return "likely cause: the model-based law contracts the error of its model (the linear loop); "
           "the trials differ from it (saturation, friction, noise, or a Q filter that is not "
           "monotonic with it); run `pdilc analyze` with the same options";
  os << "likely cause:";
  bool any = false;
  for (int a = 0; a < 2; ++a) {
    const auto h = markov_parameters(runner.axis(a).linear_loop(), s.architecture, s.lead);
    const double p = h[static_cast<std::size_t>(s.lead) - 1];
    const double diag = std::abs(
        s.q.is_scalar()
            ? s.q.scalar() *
                  (1.0 - s.coeffs[a].a * p -
                   (s.lead > 1 ? s.coeffs[a].b * h[static_cast<std::size_t>(s.lead) - 2] : 0.0))
            : 1.0 - s.coeffs[a].a * p);
    if (diag > 1.0) {
      // Enough digits to show the excess over 1 (1 + 1.2e-05 would print as 1 at 4 digits).
      std::ostringstream d;
      d.precision(diag - 1.0 < 1e-3 ? 10 : 4);
      d << diag;
      if (diag - 1.0 < 1e-9) d.str("1 + " + format_number("%.3g", diag - 1.0));
      os << " axis " << Stage::axis_name(a) << ": h(" << s.lead << ") = " << p
         << " gives |q(1 - a h(m) - b h(m-1))| = " << d.str() << " > 1, condition (23) fails;";
      any = true;
    }
  }
  if (!any)
    os << " condition (23) holds on the diagonal, so this is a learning transient that grows (the "
          "2-norm or the frequency-domain bound exceeds 1);";
  os << " run `pdilc analyze` with the same options";
  return os.str();
}

}  // namespace

LearningRun run_learning(const TrialRunner& runner, const LearningSetup& s, const RunOptions& opt,
                         std::shared_ptr<const LearningLaw> law) {
  LearningRun run;
  const bool learning = s.controller != ControllerKind::fb;
  std::unique_ptr<LearningStep> step;
  // tables: applied in the next trial; previous: applied in the last accepted trial.
  Tables tables, previous;
  if (learning) {
    step = std::make_unique<LearningStep>(runner, s, std::move(law));
    tables = previous = step->zero_tables();
  }
  // Two trial buffers: `trace` receives the running trial, run.last holds the last accepted one
  // (swapped, never copied, so a diverged trial never overwrites what the report shows).
  TrialTrace trace;
  IterationRecord fb_record;
  const int total = learning ? s.iterations : 0;
  const auto stop_diverged = [&](const std::string& why) {
    run.status = RunStatus::diverged;
    run.message = why + "; " + divergence_cause(runner, s);
    // The tables applied in the last accepted trial are the previous ones.
    if (learning)
      for (int a = 0; a < 2; ++a) run.learned[a] = previous[a];
  };
  for (int j = 0; j <= total; ++j) {
    const bool with_contour = opt.contour_each_iteration || j == 0 || j == total;
    // Per-sample contour errors only where a trace is kept (first and last trial).
    const ContourMode mode = (j == 0 && opt.keep_first_trial) || j == total
                                 ? ContourMode::per_sample
                             : with_contour ? ContourMode::rms
                                            : ContourMode::none;
    try {
      if (learning)
        step->run_trial(j > 0 ? &tables : nullptr, trace, mode, j);
      else
        runner.run(nullptr, nullptr, s.architecture, trace, mode, j);
    } catch (const Error& e) {
      if (j == 0) throw;  // the feedback-only trial itself failed: bad input, not an outcome
      stop_diverged("diverged at iteration " + std::to_string(j) + ": " + e.what());
      break;
    }
    IterationRecord rec{j, trace.rms_x, trace.rms_y, with_contour ? trace.rms_contour : 0.0,
                        with_contour};
    if (j == 0) fb_record = rec;
    const double bound = s.divergence_factor;
    if (!finite_record(rec) ||
        (j > 0 && (rec.rms_x > bound * fb_record.rms_x || rec.rms_y > bound * fb_record.rms_y))) {
      std::ostringstream os;
      os.precision(4);
      os << "diverged at iteration " << j << ": RMS x " << rec.rms_x << " µm, y " << rec.rms_y
         << " µm passed " << bound << " x the feedback-only values (" << fb_record.rms_x << ", "
         << fb_record.rms_y << " µm)";
      stop_diverged(os.str());
      break;
    }
    run.history.push_back(rec);
    if (j == 0 && opt.keep_first_trial) run.first = trace;
    std::swap(run.last, trace);
    if (opt.on_iteration && !opt.on_iteration(rec)) break;
    if (j == total) break;
    // Update each axis' learned signal from the accepted trial's errors, as the controller
    // measured them (with a measurement model, noisy and quantised).
    step->update(tables, run.last, previous);
    tables.swap(previous);  // previous now holds the tables applied in trial j
  }
  // Completed (or stopped by the callback) right after an accepted trial: the current tables
  // are the ones that trial applied.
  if (learning && run.status == RunStatus::completed)
    for (int a = 0; a < 2; ++a) run.learned[a] = tables[a];
  // A run stopped early (divergence, callback) kept a trial without its per-sample contour.
  if (run.last.contour.empty() && !run.last.x.y.empty())
    runner.finish(run.last, ContourMode::per_sample);
  return run;
}

}  // namespace pdilc
