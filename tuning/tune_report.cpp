// The tune report: its table, JSON, markdown and figures (the computation is in tune.cpp).
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/output_directory.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/io/gnuplot.hpp"
#include "pdilc/io/json_util.hpp"
#include "pdilc/tuning/reference_laws.hpp"
#include "pdilc/tuning/tune.hpp"

namespace pdilc {

std::optional<int> TuneOutcome::iterations_to_limit(const LearningRun& run,
                                                    const LearningLimit& lim) {
  if (!lim.solved || run.history.empty() || run.status != RunStatus::completed) return std::nullopt;
  const double target = lim.rms_contour, tol = 0.05 * lim.rms_contour;
  int last_out = -1;
  for (const auto& h : run.history)
    if (h.has_contour && std::abs(h.rms_contour - target) > tol) last_out = h.iteration;
  if (last_out == run.final_record().iteration) return std::nullopt;
  return last_out + 1;
}

double TuneOutcome::verification_disagreement() const {
  if (!tuned_limit.solved || tuned_verification.history.empty() || !(tuned_limit.rms_contour > 0))
    return 0.0;
  return std::abs(tuned_verification.final_record().rms_contour - tuned_limit.rms_contour) /
         tuned_limit.rms_contour;
}

std::string TuneOutcome::verification_summary() const {
  if (tuned_verification.history.empty()) return "";
  std::ostringstream os;
  const auto& f = tuned_verification.final_record();
  os << "Verification: the tuned point learned for " << f.iteration << " iterations";
  if (tuned_verification.status != RunStatus::completed) {
    os << " and diverged (" << tuned_verification.message << ")";
  } else {
    os << ": contour RMS " << format_number("%.4f", f.rms_contour) << " µm against the limit "
       << (tuned_limit.solved ? format_number("%.4f", tuned_limit.rms_contour) + " µm"
                              : std::string("(not found)"))
       << " (" << format_number("%.3g", 100.0 * verification_disagreement()) << " % apart)";
  }
  if (verification_disagreement() > 0.01 || tuned_verification.status != RunStatus::completed)
    os << ". WARNING: the learning limit and the long run disagree by more than 1 %";
  os << ".";
  return os.str();
}

std::string TuneOutcome::summary() const {
  std::ostringstream os;
  os.precision(4);
  const bool noisy = search.best.noise_contour > 0.0;
  const double t = noisy ? search.best.expected_contour : search.best.rms_contour,
               b = noisy ? baseline.expected_contour : baseline.rms_contour;
  os << "tuned contour RMS " << t << " µm" << (noisy ? " (expected, with noise)" : "")
     << " against " << b << " µm with the paper's gains (objective "
     << settings.objective.to_string() << ", " << format_number("%.4g", b > 0.0 ? t / b : 0.0)
     << "x); " << certification_text() << "; " << search.summary();
  return os.str();
}

namespace {

// The largest contour RMS of a run after iteration `after` (0 when there is none).
const IterationRecord* worst_after(const LearningRun& r, int after) {
  const IterationRecord* w = nullptr;
  for (const auto& h : r.history)
    if (h.iteration > after && (!w || h.rms_contour > w->rms_contour)) w = &h;
  return w;
}

}  // namespace

std::string TuneOutcome::long_run_summary() const {
  if (tuned_long.history.empty()) return "";
  const int J = tuned_run.final_record().iteration;
  std::ostringstream os;
  // 4 significant digits: a tuned error of a few nm keeps its digits.
  const auto num = [](double v) { return significant(v, 4); };
  const auto& t = tuned_long.final_record();
  os << "Beyond the budget (" << t.iteration << " iterations; the objective sees iteration " << J
     << " only): tuned contour RMS " << num(tuned_run.final_record().rms_contour)
     << " µm at iteration " << J << ", " << num(t.rms_contour) << " µm at iteration " << t.iteration
     << " (RMS x " << num(t.rms_x) << ", y " << num(t.rms_y) << " µm)";
  if (const IterationRecord* w = worst_after(tuned_long, J))
    os << ", at most " << num(w->rms_contour) << " µm after iteration " << J << " (iteration "
       << w->iteration << ")";
  if (tuned_long.status != RunStatus::completed) os << "; " << tuned_long.message;
  const auto& b = baseline_long.final_record();
  os << ". Paper gains: ";
  if (baseline_long.status == RunStatus::completed)
    os << num(b.rms_contour) << " µm at iteration " << b.iteration << " ("
       << format_number("%.3g", b.rms_contour / baseline_run.final_record().rms_contour)
       << "x its value at iteration " << J << ")";
  else
    os << baseline_long.message.substr(0, baseline_long.message.find(';'));  // "diverged at ..."
  os << ".";
  const double rise = t.rms_contour / tuned_run.final_record().rms_contour;
  if (rise > 1.2)
    os << " The tuned contour error rises " << format_number("%.2f", rise) << "x after iteration "
       << J << ": the search found a point where the learning transient is favourable at iteration "
       << J
       << " (sigma close to 1: it is still learning there). For a controller judged on its "
          "converged error, tune with a larger --iterations.";
  return os.str();
}

std::string format_tune_table(const TuneOutcome& o) {
  std::ostringstream os;
  const int J = o.tuned_run.final_record().iteration;
  // 4 significant digits: a tuned error of a few nm keeps its digits.
  const auto num = [](double v) { return significant(v, 4); };
  const auto row = [&](const std::string& name, const LearningRun* r, const LearningLimit* lim,
                       const LearningRun* verification, const Evaluation& ev) {
    os << "| " << name << " | ";
    if (!r)
      os << "-";
    else if (r->status == RunStatus::completed)
      os << num(r->final_record().rms_contour);
    else
      os << "diverged";
    os << " | ";
    // With measurement noise the converged contour is the expected one (never below the noise
    // floor), the noise-free limit beside it.
    if (lim && lim->reached() && ev.noise_contour > 0.0)
      os << num(ev.expected_contour) << " with noise (noise-free " << num(lim->rms_contour)
         << ") | " << num(lim->rms_x) << " | " << num(lim->rms_y) << " | ";
    else if (lim && lim->reached())
      os << num(lim->rms_contour) << " | " << num(lim->rms_x) << " | " << num(lim->rms_y) << " | ";
    else
      os << "not reached (rho = "
         << format_number("%.6g", std::max(ev.constraints.rho[0], ev.constraints.rho[1]))
         << ") | - | - | ";
    const auto it =
        lim && verification ? TuneOutcome::iterations_to_limit(*verification, *lim) : std::nullopt;
    os << (it ? std::to_string(*it) : std::string("-")) << " |\n";
  };
  os << "| gains | RMS contour at J = " << J
     << " [µm] | converged contour [µm] | converged x [µm] | converged y [µm] | iterations to "
        "5 % of converged |\n"
     << "|---|---|---|---|---|---|\n";
  row("paper (Table 1; parallel, m = 1, Q = lowpass:2:1)", &o.baseline_run, &o.baseline_limit,
      &o.baseline_verification, o.baseline);
  row("paper, literal reading (Q = none)", nullptr, nullptr, nullptr, o.literal);
  row("tuned", &o.tuned_run, &o.tuned_limit, &o.tuned_verification, o.search.best);
  const double b = o.baseline.rms_contour;
  os << "\ntuned / paper contour RMS (objective " << o.settings.objective.to_string()
     << "): " << format_number("%.4g", b > 0.0 ? o.search.best.rms_contour / b : 0.0) << "\n";
  if (const std::string v = o.verification_summary(); !v.empty()) os << "\n" << v << "\n";
  if (!o.references.empty()) {
    os << "\nReferences, what the stage model permits: model-based laws at their learning limit "
          "on the tuned point's loop (its feedback gains, architecture and Q; not searched):\n\n"
          "| law | converged x [µm] | converged y [µm] | converged contour [µm] | how |\n"
          "|---|---|---|---|---|\n"
       << format_reference_rows(o.references);
    const ReferenceRow* best = nullptr;
    for (const ReferenceRow& r : o.references)
      if (r.reached && (!best || r.rms_contour < best->rms_contour)) best = &r;
    if (best && o.tuned_limit.reached() && best->rms_contour > 0.0)
      os << "\nThe tuned PD-type law converges to "
         << format_number("%.3g", o.tuned_limit.rms_contour / best->rms_contour) << "x the "
         << best->law << " limit (" << format_number("%.4g", best->rms_contour) << " µm).\n";
  }
  if (const std::string l = o.long_run_summary(); !l.empty()) os << "\n" << l << "\n";
  return os.str();
}

namespace {

nlohmann::json gains_json(const PidGains& g) { return {{"kp", g.kp}, {"ki", g.ki}, {"kd", g.kd}}; }

}  // namespace

nlohmann::json tune_to_json(const TuneOutcome& o) {
  const TuneCandidate& c = o.search.best.candidate;
  const ConstraintValues& k = o.search.best.constraints;
  nlohmann::json j;
  const auto converged = [](const LearningLimit& l) {
    return l.reached() ? nlohmann::json(l.rms_contour) : nlohmann::json(nullptr);
  };
  // rms_*: the objective's values (the limit, or after J iterations); *_at_iterations: at J.
  j["objective"] = o.settings.objective.to_string();
  j["baseline"] = {{"rms_x", o.baseline.rms_x},
                   {"rms_y", o.baseline.rms_y},
                   {"rms_contour", o.baseline.rms_contour},
                   {"rms_contour_at_iterations", o.baseline_run.final_record().rms_contour},
                   {"rms_contour_converged", converged(o.baseline_limit)},
                   {"iterations_to_converge", optional_json(TuneOutcome::iterations_to_limit(
                                                  o.baseline_verification, o.baseline_limit))},
                   {"setup", o.baseline_setup.describe()}};
  j["literal"] = {{"q", "none"},
                  {"rho", std::max(o.literal.constraints.rho[0], o.literal.constraints.rho[1])},
                  {"rms_contour_converged", nullptr}};
  nlohmann::json tuned;
  tuned["rms_x"] = o.search.best.rms_x;
  tuned["rms_y"] = o.search.best.rms_y;
  tuned["rms_contour"] = o.search.best.rms_contour;
  tuned["rms_contour_at_iterations"] = o.tuned_run.final_record().rms_contour;
  tuned["iterations"] = o.tuned_run.final_record().iteration;
  tuned["rms_contour_converged"] = converged(o.tuned_limit);
  tuned["iterations_to_converge"] =
      optional_json(TuneOutcome::iterations_to_limit(o.tuned_verification, o.tuned_limit));
  tuned["limit"] = {{"reached", o.tuned_limit.reached()},
                    {"residual", o.tuned_limit.residual},
                    {"trial_maps", o.tuned_limit.trial_maps},
                    {"summary", o.tuned_limit.summary()}};
  if (!o.tuned_verification.history.empty())
    tuned["verification"] = {{"iterations", o.tuned_verification.final_record().iteration},
                             {"rms_contour", o.tuned_verification.final_record().rms_contour},
                             {"disagreement", o.verification_disagreement()},
                             {"warning", o.verification_disagreement() > 0.01 ||
                                             o.tuned_verification.status != RunStatus::completed}};
  tuned["gains"] = {
      {"feedback", {{"x", gains_json(c.feedback[0])}, {"y", gains_json(c.feedback[1])}}},
      {"learning", {{"x", gains_json(c.learning[0])}, {"y", gains_json(c.learning[1])}}},
      {"architecture", to_string(c.architecture)},
      {"lead", c.lead},
      {"q", c.q_spec().to_string()},
      {"dx_um", o.tuned_setup.controller == ControllerKind::pdilc ? o.tuned_setup.step : 0.0}};
  for (int a = 0; a < 2; ++a) {
    const std::string ax = Stage::axis_name(a);
    const auto& cert = o.certificate.axes[a];
    tuned["spectral_radius"][ax] = cert.spectral_radius;
    tuned["norm2"][ax] = cert.norm2;
    tuned["freq_sup"][ax] = cert.freq_valid ? cert.freq_sup : 0.0;
    tuned["sensitivity_peak"][ax] = k.ms[a];
    tuned["u_peak"][ax] = k.u_peak[a];
    tuned["u_bound"][ax] = o.settings.u_bound[a];
    j["baseline"]["u_peak"][ax] = o.baseline.constraints.u_peak[a];
  }
  tuned["monotonic_certified"] = o.certified_monotonic;
  tuned["verification_diverged_at_trial"] = o.diverged_at_trial();
  if (o.coupled)
    tuned["coupled"] = {{"spectral_radius", o.coupled->spectral_radius},
                        {"norm2", o.coupled->norm2},
                        {"freq_sup", o.coupled->freq_valid ? o.coupled->freq_sup : 0.0},
                        {"monotonic", o.coupled->monotonic}};
  tuned["require"] = to_string(o.settings.requirement);
  tuned["at_bounds"] = nlohmann::json::array();
  for (const BoundContact& b : o.at_bounds)
    tuned["at_bounds"].push_back({{"name", b.name},
                                  {"bound", b.upper ? "upper" : "lower"},
                                  {"value", b.value},
                                  {"limit", b.bound},
                                  {"reason", b.reason}});
  tuned["widened"] = o.widened;
  tuned["noise_floor_contour"] = o.search.best.noise_contour;
  tuned["expected_rms_contour"] = o.search.best.noise_contour > 0.0 ? o.search.best.expected_contour
                                                                    : o.search.best.rms_contour;
  tuned["feedback_only_rms_contour"] = o.feedback_only_rms;
  tuned["worst_trial"] = {{"rms_contour", o.worst_trial_rms}, {"iteration", o.worst_trial}};
  if (o.settings.max_transient > 0.0) tuned["transient_ratio"] = k.transient;
  const auto long_json = [](const LearningRun& r, int after) {
    nlohmann::json l;
    const auto& f = r.final_record();
    l = {{"iterations", f.iteration},
         {"status", r.status == RunStatus::completed ? "completed" : "diverged"},
         {"rms_x", f.rms_x},
         {"rms_y", f.rms_y},
         {"rms_contour", f.rms_contour}};
    if (const IterationRecord* w = worst_after(r, after)) {
      l["max_rms_contour_after_budget"] = w->rms_contour;
      l["max_iteration"] = w->iteration;
    }
    return l;
  };
  if (!o.tuned_long.history.empty()) {
    const int J = o.tuned_run.final_record().iteration;
    tuned["long_run"] = long_json(o.tuned_long, J);
    j["baseline"]["long_run"] = long_json(o.baseline_long, J);
  }
  tuned["setup"] = o.tuned_setup.describe();
  tuned["feedforward_source"] = o.config.feedforward_source;
  j["references"] = reference_rows_to_json(o.references);
  j["tuned"] = tuned;
  j["ratio"] =
      o.baseline.rms_contour > 0.0 ? o.search.best.rms_contour / o.baseline.rms_contour : 0.0;
  j["evaluations"] = o.search.evaluations;
  j["feasible_evaluations"] = o.search.feasible_evaluations;
  j["termination"] = to_string(o.search.termination);
  j["seconds"] = o.seconds;
  j["units"] = "µm";
  require_finite_json(j);
  return j;
}

std::string write_tune_report(const TuneRequest& req, const TuneOutcome& o,
                              const std::string& out_dir) {
  OutputDirectory out(out_dir);  // written whole or not at all
  const std::string& dir = out.staging();
  const TuneCandidate& c = o.search.best.candidate;
  const ConstraintValues& k = o.search.best.constraints;
  std::ostringstream md;
  md << "# pdilc tune\n\nScenario: " << req.trajectory.description << ". Controller "
     << to_string(req.settings.controller) << ", objective: RMS exact contour error ";
  if (req.settings.objective.kind == ObjectiveKind::converged)
    md << "of the learning limit (converged)";
  else if (req.settings.objective.kind == ObjectiveKind::at)
    md << "after " << req.settings.iterations << " iterations";
  else
    md << "averaged over iterations 1.." << req.settings.iterations;
  if (req.settings.weight_axes > 0) md << " + " << req.settings.weight_axes << " (RMS x + RMS y)";
  if (req.settings.weight_speed > 0)
    md << " + " << req.settings.weight_speed << " mean RMS contour over the iterations";
  md << ".\n\n";
  for (const std::string& line : tune_findings(o)) md << "- " << line << "\n";
  md << "\n"
     << format_tune_table(o) << "\n## Tuned settings\n\n"
     << c.describe() << "\n\n"
     << "## Constraints at the tuned point\n\n| axis | Ms (<= " << req.settings.ms_max
     << ") | rho (eq. (23)) | sigma | sup |Q(1-LH)| | max |u| | bound on max |u| "
        "|\n|---|---|---|---|---|---|---|\n";
  for (int a = 0; a < 2; ++a) {
    const auto& cert = o.certificate.axes[a];
    md << "| " << Stage::axis_name(a) << " | " << format_number("%.3f", k.ms[a]) << " | "
       << format_number("%.6f", cert.spectral_radius) << " | " << format_number("%.6f", cert.norm2)
       << " | " << (cert.freq_valid ? format_number("%.6f", cert.freq_sup) : std::string("-"))
       << " | " << format_number("%.3f", k.u_peak[a]) << " | "
       << (o.settings.u_bound[a] > 0.0 ? format_number("%.3f", o.settings.u_bound[a])
                                       : std::string("none"))
       << " |\n";
  }
  md << "\n"
     << (o.verification_diverged()
             ? "Monotonic convergence is NOT certified: the verification run diverged at trial " +
                   std::to_string(o.diverged_at_trial()) + "."
         : o.certified_monotonic
             ? (o.coupled ? "Monotonic convergence is certified by the analysis of the joint "
                            "iteration of both axes and the coupling (sigma < 1)."
                          : "Monotonic convergence is certified by the analysis (sigma < 1 on "
                            "both axes).")
             : "Monotonic convergence is NOT certified by the full analysis.")
     << "\n\n";
  if (o.coupled)
    md << "CCILC couples the axes: the per-axis rows below analyse each axis' learning with the "
          "coupling removed (context, not a certificate). The joint iteration: "
       << o.coupled->summary() << "\n\n";
  md << o.certificate.summary() << "\n\nSearch: " << o.search.summary() << "\n\n";
  // Figures: contour RMS per iteration, XY path.
  PlotSpec conv;
  conv.title = "RMS contour error per iteration";
  conv.xlabel = "iteration";
  conv.ylabel = "RMS contour error [µm]";
  conv.logy = true;
  // With a long run: its whole history (its first J iterations are the budget's run) and a
  // mark at J.
  const bool long_run = !o.tuned_long.history.empty();
  double lo = 0.0, hi = 0.0;
  const std::array<const LearningRun*, 2> runs =
      long_run ? std::array<const LearningRun*, 2>{&o.baseline_long, &o.tuned_long}
               : std::array<const LearningRun*, 2>{&o.baseline_run, &o.tuned_run};
  for (const LearningRun* r : runs) {
    PlotSeries s;
    s.title = r == &o.baseline_run || r == &o.baseline_long ? "paper gains" : "tuned";
    for (const auto& h : r->history) {
      s.x.push_back(h.iteration), s.y.push_back(h.rms_contour);
      if (h.rms_contour > 0.0) {
        lo = lo > 0.0 ? std::min(lo, h.rms_contour) : h.rms_contour;
        hi = std::max(hi, h.rms_contour);
      }
    }
    conv.series.push_back(s);
  }
  if (long_run && lo > 0.0) {
    const double J = o.tuned_run.final_record().iteration;
    conv.series.push_back(
        {{J, J}, {lo, hi}, "budget J (the objective)", "lines dt 2 lc rgb '#777777'"});
  }
  plot_to_file(conv, dir + "/tune_contour_rms.png");
  PlotSpec xy;
  xy.title = "XY path, last iteration";
  xy.xlabel = "x [µm]";
  xy.ylabel = "y [µm]";
  xy.series.push_back(
      {req.trajectory.x, req.trajectory.y, "reference", "lines lw 3 lc rgb '#999999'"});
  xy.series.push_back({o.baseline_run.last.x.y, o.baseline_run.last.y.y, "paper gains"});
  xy.series.push_back({o.tuned_run.last.x.y, o.tuned_run.last.y.y, "tuned"});
  plot_to_file(xy, dir + "/tune_xy.png");
  std::vector<PlotSpec> panels(2);
  for (int a = 0; a < 2; ++a) {
    panels[a].title = std::string(Stage::axis_name(a)) + "-axis error, last iteration";
    panels[a].xlabel = "t [s]";
    panels[a].ylabel = std::string("e_") + Stage::axis_name(a) + " [µm]";
    panels[a].series.push_back({req.trajectory.t,
                                a == 0 ? o.baseline_run.last.x.e : o.baseline_run.last.y.e,
                                "paper gains"});
    panels[a].series.push_back(
        {req.trajectory.t, a == 0 ? o.tuned_run.last.x.e : o.tuned_run.last.y.e, "tuned"});
  }
  plot_stack_to_file(panels, dir + "/tune_axis_errors.png");
  md << "![contour RMS](tune_contour_rms.png)\n\n![XY](tune_xy.png)\n\n![axis "
        "errors](tune_axis_errors.png)\n\n"
     << "Tuned config: `tuned.toml` (read by `pdilc export`).\n";
  write_tuned_config(dir + "/tuned.toml", o.config);
  write_file_atomic(dir + "/report.md", md.str());
  out.commit();
  return md.str();
}

}  // namespace pdilc
