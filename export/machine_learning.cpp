#include "pdilc/export/machine_learning.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "pdilc/base/error.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/export/tuned_trial.hpp"
#include "pdilc/learning/learning_step.hpp"

namespace pdilc {
namespace {

double peak_abs(const std::vector<double>& v) {
  double p = 0.0;
  for (double x : v) p = std::max(p, std::abs(x));
  return p;
}

double travel(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  const auto mm = std::minmax_element(v.begin(), v.end());
  return *mm.second - *mm.first;
}

std::string um(double v) { return format_number("%.4g", v) + " µm"; }

// The measured trial as the learning step reads it: reference, measured output, error
// r - y, and the exact contour error of the measured path.
TrialTrace measured_trace(const TrialRunner& runner, const Trajectory& tr, const MeasuredTrial& m) {
  TrialTrace t;
  for (int a = 0; a < 2; ++a) {
    AxisTrace& at = a == 0 ? t.x : t.y;
    at.r = m.has_reference() ? m.ref[a] : (a == 0 ? tr.x : tr.y);
    at.y = m.y[a];
    at.e.resize(at.r.size());
    for (std::size_t k = 0; k < at.r.size(); ++k) at.e[k] = at.r[k] - at.y[k];
    at.error_rms = at.rms_e();
  }
  runner.finish(t, ContourMode::per_sample);
  return t;
}

// Throws unless both measured paths stay within `tolerance` of the larger axis travel from the
// model's prediction of this trial: a record of another trajectory, or shifted by a work offset
// or in time, is farther; a plant that differs from the model, by a fraction of its error.
void require_path_aligned(const TrialTrace& predicted, const MeasuredTrial& m, const Trajectory& tr,
                          double tolerance) {
  const double limit = tolerance * std::max(travel(tr.x), travel(tr.y));
  for (int a = 0; a < 2; ++a) {
    const std::vector<double>& y = (a == 0 ? predicted.x : predicted.y).y;
    std::size_t worst = 0;
    for (std::size_t k = 1; k < y.size(); ++k)
      if (std::abs(m.y[a][k] - y[k]) > std::abs(m.y[a][worst] - y[worst])) worst = k;
    const double d = std::abs(m.y[a][worst] - y[worst]);
    const char* ax = a == 0 ? "x" : "y";
    require(d <= limit, m.path, ":", m.lines[worst], ": sample ", worst, ": ", ax, " = ",
            m.y[a][worst], " µm is ", d, " µm off the model's prediction for this trial (",
            y[worst], " µm) on ", tr.name, ": expected within ", limit, " µm (--path-tolerance ",
            tolerance,
            " of the travel; is this a trial of the config's trajectory, from its start?)");
  }
}

double effort_bound(const TunedConfig& c, int axis, const std::string& spec) {
  if (spec == "none") return 0.0;
  if (spec != "auto") return std::strtod(spec.c_str(), nullptr);
  const auto& lim = c.stage.axis(axis).u_limit;
  return lim ? *lim : 0.0;
}

// The model's linear part (saturation and friction dropped, as a model-based learning law's
// model): what the predictions are simulated on; the effort bound checks the saturation.
TunedConfig linear_part(const TunedConfig& c) {
  TunedConfig l = c;
  for (int a = 0; a < 2; ++a) {
    l.stage.axis(a).u_limit.reset();
    l.stage.axis(a).friction = Friction{};
    l.stage.axis(a).measurement = Measurement{};
  }
  return l;
}

TunedConfig with_tables(const TunedConfig& c, const Tables& t, const Trajectory& tr) {
  TunedConfig n = c;
  for (int a = 0; a < 2; ++a) n.feedforward[a] = t[a];
  n.feedforward_source = "trials";
  const TrialTrace model = run_tuned_trial(linear_part(n), tr);
  n.rms_x = model.rms_x, n.rms_y = model.rms_y, n.rms_contour = model.rms_contour;
  n.validate();
  return n;
}

}  // namespace

void LearnOptions::validate() const {
  require(std::isfinite(max_rise) && max_rise >= 0.0, "--max-rise ", max_rise,
          ": expected a fraction >= 0 (0.1: 10 %)");
  require(std::isfinite(max_step) && max_step >= 0.0, "--max-step ", max_step,
          ": expected a cap >= 0 (0: none) [table units]");
  char* end = nullptr;
  const double v = std::strtod(max_effort.c_str(), &end);
  require(max_effort == "auto" || max_effort == "none" ||
              (!max_effort.empty() && *end == '\0' && std::isfinite(v) && v > 0.0),
          "--max-effort ", max_effort, ": expected auto, none or a bound > 0 [input units]");
  require(std::isfinite(path_tolerance) && path_tolerance > 0.0, "--path-tolerance ",
          path_tolerance, ": expected a fraction of the travel > 0");
  require(std::isfinite(reference_tolerance_um), "--reference-tolerance: not finite");
}

TunedConfig reset_tables(const TunedConfig& c) {
  c.validate();
  const Trajectory tr = tuned_config_trajectory(c);
  require_config_fits(c, tr);
  Tables zero;
  for (int a = 0; a < 2; ++a) zero[a].assign(c.feedforward[a].size(), 0.0);
  return with_tables(c, zero, tr);
}

LearnOutcome learn_from_trial(const TunedConfig& c, const MeasuredTrial& m,
                              const std::vector<LearningLogRow>& log, const LearnOptions& o) {
  o.validate();
  c.validate();
  const Trajectory tr = tuned_config_trajectory(c);
  require_config_fits(c, tr);
  require(m.size() == tr.size(), m.path, ": ", m.size(), " samples: expected ", tr.size(),
          " (the config's trajectory ", tr.name, ")");
  require_reference_matches(
      m, tr,
      o.reference_tolerance_um < 0 ? default_reference_tolerance_um(tr) : o.reference_tolerance_um);
  // The config's learning step on the model's linear part (its sensor model dropped too: the
  // errors are measured).
  const TunedConfig lin = linear_part(c);
  const Stage& stage = lin.stage;
  const LearningSetup setup = resolve_learning(stage, tr, c.learning);
  const TrialRunner runner(stage, tr, Integrator::exact);
  LearningStep step(runner, setup);
  for (int a = 0; a < 2; ++a)
    require(c.feedforward[a].size() == step.table_size(a), "tuned config: feedforward.",
            Stage::axis_name(a), " has ", c.feedforward[a].size(), " entries: expected ",
            step.table_size(a), " for its learning settings on ", tr.name);
  // The model's trial with the tables applied: its prediction of this one.
  const TrialTrace predicted = run_tuned_trial(lin, tr);
  require_path_aligned(predicted, m, tr, o.path_tolerance);
  const TrialTrace trace = measured_trace(runner, tr, m);

  const Tables applied{c.feedforward[0], c.feedforward[1]};
  Tables next;
  step.update(applied, trace, next);
  LearnOutcome out;
  LearningLogRow& row = out.row;
  row.trial = static_cast<int>(log.size()) + 1;
  row.rms_x = trace.rms_x, row.rms_y = trace.rms_y, row.rms_contour = trace.rms_contour;
  row.table_peak = std::max(peak_abs(applied[0]), peak_abs(applied[1]));
  double change = 0.0;
  for (int a = 0; a < 2; ++a)
    for (std::size_t i = 0; i < next[a].size(); ++i) {
      require(std::isfinite(next[a][i]), "learn: the next table ", Stage::axis_name(a), " entry ",
              i, " is not finite");
      double d = next[a][i] - applied[a][i];
      if (o.max_step > 0.0) d = std::clamp(d, -o.max_step, o.max_step);
      next[a][i] = applied[a][i] + d;
      change = std::max(change, std::abs(d));
    }

  // The model's trials: feedback only, and with the next tables.
  row.predicted_contour = predicted.rms_contour;
  const TunedConfig fb = reset_tables(c);
  out.next = with_tables(c, next, tr);
  const TrialTrace next_trial = run_tuned_trial(linear_part(out.next), tr);
  row.next_predicted_contour = out.next.rms_contour;

  const std::string who = "trial " + std::to_string(row.trial) + " (" + m.path + ")";
  const double rise = 1.0 + o.max_rise;
  const std::string pct = format_number("%g", 100.0 * o.max_rise) + " %";
  if (const LearningLogRow* prev = last_accepted(log);
      prev && row.rms_contour > rise * prev->rms_contour)
    out.reason = who + ": measured contour RMS " + um(row.rms_contour) + " exceeds trial " +
                 std::to_string(prev->trial) + "'s " + um(prev->rms_contour) + " by more than " +
                 pct + " (--max-rise)";
  const LearningLogRow* fb_row = last_feedback_only(log);
  out.feedback_only_measured = fb_row != nullptr;
  out.feedback_only_contour = fb_row ? fb_row->rms_contour : fb.rms_contour;
  if (out.reason.empty() && row.table_peak > 0.0 &&
      row.rms_contour > rise * out.feedback_only_contour)
    out.reason =
        who + ": measured contour RMS " + um(row.rms_contour) + " exceeds the " +
        (fb_row ? "measured feedback-only trial's (trial " + std::to_string(fb_row->trial) + ") "
                : std::string("model's feedback-only ")) +
        um(out.feedback_only_contour) + " by more than " + pct + " (--max-rise)";
  for (int a = 0; a < 2; ++a) {
    const AxisTrace& at = a == 0 ? next_trial.x : next_trial.y;
    out.effort_peak[a] = peak_abs(at.u);
    out.effort_bound[a] = effort_bound(c, a, o.max_effort);
    if (out.reason.empty() && out.effort_bound[a] > 0.0 && out.effort_peak[a] > out.effort_bound[a])
      out.reason = who + ": the next table needs a peak |u_" + Stage::axis_name(a) + "| of " +
                   format_number("%.4g", out.effort_peak[a]) + " on the model, beyond the bound " +
                   format_number("%.4g", out.effort_bound[a]) + " [input units] (--max-effort " +
                   o.max_effort + ")";
  }
  out.accepted = out.reason.empty();
  row.accepted = out.accepted;
  row.table_change = out.accepted ? change : 0.0;
  if (!out.accepted) row.next_predicted_contour = 0.0;
  return out;
}

std::string LearnOutcome::summary() const {
  const LearningLogRow& r = row;
  std::string s = "trial " + std::to_string(r.trial) + ": RMS x " + um(r.rms_x) + ", y " +
                  um(r.rms_y) + ", contour " + um(r.rms_contour) + " (the model predicted " +
                  um(r.predicted_contour) + ")";
  if (!accepted) return s + "; refused: " + reason + "; the table applied is kept";
  return s + "; table change " + format_number("%.4g", r.table_change) +
         " (peak); the next table: the model predicts " + um(r.next_predicted_contour);
}

nlohmann::json LearnOutcome::to_json() const {
  nlohmann::json j;
  j["trial"] = row.trial;
  j["accepted"] = accepted;
  if (!accepted) j["reason"] = reason;
  j["measured"] = {
      {"rms_x_um", row.rms_x}, {"rms_y_um", row.rms_y}, {"rms_contour_um", row.rms_contour}};
  j["predicted_rms_contour_um"] = row.predicted_contour;
  j["table_peak"] = row.table_peak;
  j["table_change"] = row.table_change;
  j["feedback_only_rms_contour_um"] = feedback_only_contour;
  j["feedback_only_source"] = feedback_only_measured ? "measured" : "model";
  j["effort_peak"] = {effort_peak[0], effort_peak[1]};
  j["effort_bound"] = {effort_bound[0], effort_bound[1]};
  if (accepted) j["next_predicted_rms_contour_um"] = row.next_predicted_contour;
  return j;
}

}  // namespace pdilc
