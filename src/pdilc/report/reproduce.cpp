#include "pdilc/report/reproduce.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/output_directory.hpp"
#include "pdilc/base/parallel_for.hpp"
#include "pdilc/base/size_limits.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/io/gnuplot.hpp"
#include "pdilc/io/json_util.hpp"
#include "pdilc/report/convergence_explanation.hpp"

namespace pdilc {
namespace {

double reduction(double value, double fb) { return fb > 0.0 ? 100.0 * (1.0 - value / fb) : 0.0; }

void fill_paper(ScenarioOutcome& s) {
  if (s.name == "triangle") {
    s.paper_fb = paper::kTriangleSimFb, s.paper_tdilc = paper::kTriangleSimTdilc,
    s.paper_pdilc = paper::kTriangleSimPdilc;
    s.paper_source = "Table II (simulation)";
  } else if (s.name == "parabola") {
    s.paper_fb = paper::kParabolaExpFb, s.paper_tdilc = paper::kParabolaExpTdilc,
    s.paper_pdilc = paper::kParabolaExpPdilc;
    s.paper_source = "Table IV (experiment; the paper has no simulation of the parabola)";
  } else {
    s.paper_source = "none (not a paper scenario)";
  }
}

}  // namespace

const ControllerOutcome& ScenarioOutcome::by_name(const std::string& c) const {
  return c == "fb" ? fb : c == "tdilc" ? tdilc : pdilc;
}

ReproduceResult run_reproduce(const Stage& stage, const ReproduceSettings& rs) {
  require_thread_count(rs.threads);
  const auto t0 = std::chrono::steady_clock::now();
  ReproduceResult result;
  result.settings = rs;
  for (const auto& name : rs.scenarios) {
    ScenarioOutcome s;
    s.name = name;
    s.trajectory = make_trajectory(name, stage.ts_s);
    fill_paper(s);
    result.scenarios.push_back(std::move(s));
  }
  // One job per scenario and controller; they share nothing mutable.
  struct Job {
    const Trajectory* tr;
    ControllerOutcome* out;
    ControllerKind kind;
    QFilterSpec q;
    bool paper_pdilc = true;  // PDILC: the paper-literal table (pinned ends, measured index)
  };
  const QFilterSpec variant =
      rs.variant_q == "none" ? QFilterSpec{} : QFilterSpec::parse(rs.variant_q);
  std::vector<Job> jobs;
  for (auto& s : result.scenarios) {
    jobs.push_back({&s.trajectory, &s.fb, ControllerKind::fb, rs.q});
    jobs.push_back({&s.trajectory, &s.tdilc, ControllerKind::tdilc, rs.q});
    jobs.push_back({&s.trajectory, &s.pdilc, ControllerKind::pdilc, rs.q});
    if (rs.variant_q != "none") {
      s.has_variant = true;
      jobs.push_back({&s.trajectory, &s.variant_tdilc, ControllerKind::tdilc, variant});
      jobs.push_back({&s.trajectory, &s.variant_pdilc, ControllerKind::pdilc, variant});
    }
    jobs.push_back({&s.trajectory, &s.default_pdilc, ControllerKind::pdilc,
                    s.has_variant ? variant : rs.q, false});
  }
  std::vector<std::string> errors(jobs.size());
  const auto work = [&](std::size_t i) {
    try {
      const Job& job = jobs[i];
      LearningSettings ls;
      ls.controller = job.kind;
      ls.iterations = rs.iterations;
      ls.q = job.q;
      ls.lead = rs.lead;
      ls.architecture = rs.architecture;
      if (job.paper_pdilc) {
        ls.ends = PdilcEnds::pinned;
        ls.index = PdilcIndex::measured;
      }
      job.out->controller = to_string(job.kind);
      job.out->setup = resolve_learning(stage, *job.tr, ls);
      const TrialRunner runner(stage, *job.tr, Integrator::exact);
      job.out->run = run_learning(runner, job.out->setup);
      job.out->estimators =
          runner.contour().all(job.out->run.last.x.y.data(), job.out->run.last.y.y.data()).rms();
      if (rs.analysis && job.kind != ControllerKind::fb) {
        const AxisLoop& lx = runner.axis(0).linear_loop();
        const AxisLoop& ly = runner.axis(1).linear_loop();
        job.out->convergence = analyze_convergence(lx, ly, job.out->setup, job.tr->size());
        explain_convergence(job.out->convergence, lx, ly, job.out->setup);
        job.out->analysed = true;
      }
    } catch (const std::exception& e) {
      errors[i] = e.what();
    }
  };
  parallel_for(jobs.size(), rs.threads, work);
  for (const auto& e : errors)
    if (!e.empty()) throw Error(e);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

std::string format_reproduce_table(const ScenarioOutcome& s, bool variant) {
  std::ostringstream os;
  os << "| " << s.name
     << (variant ? " (Q = " + s.variant_tdilc.setup.q.spec().to_string() + ")" : std::string())
     << " | RMS x [µm] | paper | RMS y [µm] | paper | RMS contour [µm] | paper | contour vs FB | "
        "paper | iterations to 5% |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  const auto line = [&](const char* label, const ControllerOutcome& c, const paper::RmsRow& p,
                        bool is_fb) {
    const auto& f = c.run.final_record();
    os << "| " << label << " | " << format_number("%.2f", f.rms_x) << " | "
       << format_number("%.2f", p.x) << " | " << format_number("%.2f", f.rms_y) << " | "
       << format_number("%.2f", p.y) << " | " << format_number("%.2f", f.rms_contour) << " | "
       << format_number("%.2f", p.contour) << " | ";
    if (is_fb) {
      os << "- | - | - |";
    } else {
      os << format_number("%+.0f%%", -reduction(f.rms_contour, s.fb.run.final_record().rms_contour))
         << " | " << format_number("%+.0f%%", -reduction(p.contour, s.paper_fb.contour)) << " | "
         << (c.run.status == RunStatus::completed
                 ? std::to_string(c.run.iterations_to_converge().value_or(0))
                 : std::string("- (diverged)"))
         << " |";
    }
    os << "\n";
  };
  line("FB", s.fb, s.paper_fb, true);
  line("FB + TDILC", variant ? s.variant_tdilc : s.tdilc, s.paper_tdilc, false);
  line("FB + PDILC", variant ? s.variant_pdilc : s.pdilc, s.paper_pdilc, false);
  // pdilc's default beside the paper's reading, in the table whose Q it shares.
  if (variant == s.has_variant)
    line("FB + PDILC, pdilc's default (rests in time, commanded index)", s.default_pdilc,
         s.paper_pdilc, false);
  return os.str();
}

std::string format_convergence_table(const ScenarioOutcome& s) {
  std::ostringstream os;
  os << "| controller | axis | p1 = h(1) | rho (eq. (23)) | sigma | sup \\|Q(1-LH)\\| | "
        "asymptotically stable | monotonic |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  const auto rows = [&](const ControllerOutcome& c) {
    if (!c.analysed) return;
    for (int a = 0; a < 2; ++a) {
      const AxisConvergence& r = c.convergence.axes[a];
      os << "| " << c.controller << ", Q = " << c.setup.q.spec().to_string() << " | "
         << Stage::axis_name(a) << " | " << format_number("%.4g", r.first_markov) << " | "
         << format_number("%.8f", r.spectral_radius) << " | " << format_number("%.6f", r.norm2)
         << " | " << (r.freq_valid ? format_number("%.6f", r.freq_sup) : std::string("-")) << " | "
         << (r.asymptotically_stable ? "yes" : "no") << " | " << (r.monotonic ? "yes" : "no")
         << " |\n";
    }
  };
  rows(s.tdilc);
  rows(s.pdilc);
  if (s.has_variant) {
    rows(s.variant_tdilc);
    rows(s.variant_pdilc);
  }
  return os.str();
}

namespace {

nlohmann::json outcome_json(const ControllerOutcome& o) {
  const auto& f = o.run.final_record();
  nlohmann::json history = nlohmann::json::array();
  for (const auto& h : o.run.history) history.push_back(h.rms_contour);
  nlohmann::json j{{"rms_x", f.rms_x},
                   {"rms_y", f.rms_y},
                   {"rms_contour", f.rms_contour},
                   {"iterations", f.iteration},
                   {"iterations_to_converge", optional_json(o.run.iterations_to_converge())},
                   {"status", o.run.status == RunStatus::completed ? "completed" : "diverged"},
                   {"setup", o.setup.describe()},
                   {"rms_contour_history", history},
                   {"contour_estimators",
                    {{"koren_linear", o.estimators.koren_linear},
                     {"koren_circular", o.estimators.koren_circular},
                     {"yeh_hsu", o.estimators.yeh_hsu}}}};
  if (!o.run.message.empty()) j["message"] = o.run.message;
  if (o.analysed)
    for (int a = 0; a < 2; ++a) {
      const AxisConvergence& r = o.convergence.axes[a];
      j["analysis"][Stage::axis_name(a)] = {{"first_markov", r.first_markov},
                                            {"spectral_radius", r.spectral_radius},
                                            {"norm2", r.norm2},
                                            {"freq_sup", r.freq_valid ? r.freq_sup : 0.0},
                                            {"asymptotically_stable", r.asymptotically_stable},
                                            {"monotonic", r.monotonic}};
    }
  return j;
}

}  // namespace

nlohmann::json reproduce_to_json(const ReproduceResult& r) {
  nlohmann::json j;
  for (const auto& s : r.scenarios) {
    nlohmann::json sj;
    for (const char* c : {"fb", "tdilc", "pdilc"}) sj[c] = outcome_json(s.by_name(c));
    sj["pdilc_default"] = outcome_json(s.default_pdilc);
    if (s.has_variant)
      sj["variant"] = {{"q", r.settings.variant_q},
                       {"tdilc", outcome_json(s.variant_tdilc)},
                       {"pdilc", outcome_json(s.variant_pdilc)}};
    // The two readings of the paper's Q by name: the literal one (Q = none) and the low-pass.
    if (r.settings.q.kind == QFilterSpec::Kind::identity)
      sj["literal"] = {
          {"q", "none"}, {"tdilc", outcome_json(s.tdilc)}, {"pdilc", outcome_json(s.pdilc)}};
    if (s.has_variant && r.settings.variant_q.rfind("lowpass", 0) == 0)
      sj["lowpass"] = sj["variant"];
    sj["paper"] = {
        {"source", s.paper_source},
        {"fb",
         {{"rms_x", s.paper_fb.x}, {"rms_y", s.paper_fb.y}, {"rms_contour", s.paper_fb.contour}}},
        {"tdilc",
         {{"rms_x", s.paper_tdilc.x},
          {"rms_y", s.paper_tdilc.y},
          {"rms_contour", s.paper_tdilc.contour}}},
        {"pdilc",
         {{"rms_x", s.paper_pdilc.x},
          {"rms_y", s.paper_pdilc.y},
          {"rms_contour", s.paper_pdilc.contour}}}};
    sj["trajectory"] = s.trajectory.description;
    j[s.name] = sj;
  }
  j["seconds"] = r.seconds;
  j["units"] = "µm";
  require_finite_json(j);
  return j;
}

namespace {

std::vector<double> iteration_axis(const LearningRun& r) {
  std::vector<double> v;
  for (const auto& h : r.history) v.push_back(h.iteration);
  return v;
}
std::vector<double> contour_history(const LearningRun& r) {
  std::vector<double> v;
  for (const auto& h : r.history) v.push_back(h.rms_contour);
  return v;
}

}  // namespace

std::string write_reproduce_report(const Stage& stage, const ReproduceResult& r,
                                   const std::string& out_dir) {
  OutputDirectory out(out_dir);  // written whole or not at all
  const std::string& dir = out.staging();
  std::ostringstream md;
  md << "# pdilc reproduce: the paper's evaluation on the built-in stage\n\n"
     << "Stage: " << stage.description << ", Ts = " << stage.ts_s * 1e3
     << " ms. Learning: " << r.settings.iterations
     << " iterations, Q = " << r.settings.q.to_string() << ", lead m = " << r.settings.lead << ", "
     << to_string(r.settings.architecture) << " architecture (Fig. 4), Table 1's gains.\n\n"
     << "Why these settings: the paper gives no Q filter (so Q = I unless --q says otherwise), eq. "
        "(5) "
        "learns from e(k+1) (lead 1), and Fig. 4 adds the learned signal to the PID output (the "
        "parallel "
        "architecture). Nothing here is tuned toward the paper's numbers; only the trajectories' "
        "dimensions "
        "were calibrated, against the feedback-only rows (docs/trajectories.md).\n\n";
  for (const auto& s : r.scenarios) {
    md << "## " << s.name << "\n\n"
       << s.trajectory.description << "\n\nPaper numbers: " << s.paper_source << ".\n\n"
       << format_reproduce_table(s) << "\n";
    for (const auto* c : {&s.tdilc, &s.pdilc})
      if (c->run.status != RunStatus::completed)
        md << "- " << c->controller << ": " << c->run.message << "\n";
    md << "\n### What the analysis says\n\n" << format_convergence_table(s) << "\n";
    // Facts of this run, stated only where the numbers say so.
    for (const auto* c : {&s.tdilc, &s.pdilc}) {
      if (!c->analysed) continue;
      const auto& h = c->run.history;
      std::size_t best = 0;
      for (std::size_t j = 1; j < h.size(); ++j)
        if (h[j].rms_contour < h[best].rms_contour) best = j;
      md << "- " << c->controller << ": the contour RMS falls from "
         << format_number("%.2f", h.front().rms_contour) << " µm to its minimum "
         << format_number("%.2f", h[best].rms_contour) << " µm at iteration " << h[best].iteration
         << " and ends at " << format_number("%.2f", h.back().rms_contour) << " µm at iteration "
         << h.back().iteration << ".";
      for (int a = 0; a < 2; ++a) {
        const AxisConvergence& cv = c->convergence.axes[a];
        if (!cv.asymptotically_stable)
          md << " Axis " << Stage::axis_name(a)
             << ": rho = " << format_number("%.6f", cv.spectral_radius)
             << " > 1, condition (23) fails (p1 = " << format_number("%.3g", cv.first_markov)
             << ").";
        else if (!cv.monotonic)
          md << " Axis " << Stage::axis_name(a)
             << ": rho < 1 but sigma = " << format_number("%.5f", cv.norm2)
             << " > 1: transients can grow before the error converges.";
      }
      md << "\n";
    }
    const auto first_below = [](const LearningRun& run, double level) {
      for (const auto& e : run.history)
        if (e.rms_contour <= level) return e.iteration;
      return -1;
    };
    const double half = 0.5 * s.fb.run.final_record().rms_contour;
    const int it_t = first_below(s.tdilc.run, half), it_p = first_below(s.pdilc.run, half);
    md << "- Speed of learning (the paper: PDILC converges faster than TDILC): the contour RMS "
          "first halves at iteration "
       << (it_t >= 0 ? std::to_string(it_t) : std::string("never")) << " with TDILC and "
       << (it_p >= 0 ? std::to_string(it_p) : std::string("never")) << " with PDILC.\n";
    if (s.tdilc.analysed)
      md << "\nIn words (TDILC, axis x): " << s.tdilc.convergence.axes[0].explanation
         << "\n\nIn words (PDILC, axis y): " << s.pdilc.convergence.axes[1].explanation << "\n";
    if (s.has_variant) {
      md << "\n### The same gains with Q = " << s.variant_tdilc.setup.q.spec().to_string()
         << "\n\nThe paper calls its Q \"a filter\" and does not specify it; a zero-phase "
            "low-pass (lowpass:2:1, the default here) is the paper-compatible reading: it pulls "
            "the "
            "iteration's spectral radius below 1 on the finite trial (see the table above), where "
            "the literal reading (Q = none) diverges.\n\n"
         << format_reproduce_table(s, true) << "\n";
      const double t = s.variant_tdilc.run.final_record().rms_contour,
                   p = s.variant_pdilc.run.final_record().rms_contour;
      md << "- With this Q, PDILC ends " << (p < t ? "below" : "above") << " TDILC in contour RMS ("
         << format_number("%.2f", p) << " against " << format_number("%.2f", t)
         << " µm); the paper reports PDILC below TDILC.\n";
    }
    md << "\n";
    const std::string base = dir + "/" + s.name;
    // Fig. 5 / 6(b) / 8(b): RMS contour error against iteration.
    PlotSpec conv;
    conv.title = s.name + ": RMS contour error per iteration";
    conv.xlabel = "iteration";
    conv.ylabel = "RMS contour error [µm]";
    conv.series.push_back(
        {iteration_axis(s.tdilc.run), contour_history(s.tdilc.run), "FB + TDILC"});
    conv.series.push_back(
        {iteration_axis(s.pdilc.run), contour_history(s.pdilc.run), "FB + PDILC"});
    if (s.has_variant) {
      const std::string q = " (Q = " + s.variant_tdilc.setup.q.spec().to_string() + ")";
      conv.series.push_back({iteration_axis(s.variant_tdilc.run),
                             contour_history(s.variant_tdilc.run), "FB + TDILC" + q,
                             "lines dt 3 lw 2"});
      conv.series.push_back({iteration_axis(s.variant_pdilc.run),
                             contour_history(s.variant_pdilc.run), "FB + PDILC" + q,
                             "lines dt 3 lw 2"});
    }
    conv.series.push_back(
        {{0.0, static_cast<double>(r.settings.iterations)},
         {s.fb.run.final_record().rms_contour, s.fb.run.final_record().rms_contour},
         "FB",
         "lines dt 2 lw 1"});
    plot_to_file(conv, base + "_contour_rms.png");
    // Fig. 6(a) / 8(a): XY path against the reference (last iteration).
    PlotSpec xy;
    xy.title = s.name + ": XY path (last iteration)";
    xy.xlabel = "x [µm]";
    xy.ylabel = "y [µm]";
    xy.series.push_back(
        {s.trajectory.x, s.trajectory.y, "reference", "lines lw 3 lc rgb '#999999'"});
    xy.series.push_back({s.fb.run.last.x.y, s.fb.run.last.y.y, "FB"});
    xy.series.push_back({s.tdilc.run.last.x.y, s.tdilc.run.last.y.y, "FB + TDILC"});
    xy.series.push_back({s.pdilc.run.last.x.y, s.pdilc.run.last.y.y, "FB + PDILC"});
    plot_to_file(xy, base + "_xy.png");
    // Fig. 7 / 9: axis errors against time.
    std::vector<PlotSpec> panels(2);
    for (int a = 0; a < 2; ++a) {
      panels[a].title = s.name + ": " + Stage::axis_name(a) + "-axis error (last iteration)";
      panels[a].xlabel = "t [s]";
      panels[a].ylabel = std::string("e_") + Stage::axis_name(a) + " [µm]";
      for (const auto* c : {&s.fb, &s.tdilc, &s.pdilc}) {
        const auto& e = a == 0 ? c->run.last.x.e : c->run.last.y.e;
        panels[a].series.push_back({s.trajectory.t, e,
                                    c == &s.fb      ? "FB"
                                    : c == &s.tdilc ? "FB + TDILC"
                                                    : "FB + PDILC",
                                    "lines lw 1.5"});
      }
    }
    plot_stack_to_file(panels, base + "_axis_errors.png");
    md << "![RMS contour error per iteration](" << s.name << "_contour_rms.png)\n\n"
       << "![XY path](" << s.name << "_xy.png)\n\n"
       << "![axis errors](" << s.name << "_axis_errors.png)\n\n";
  }
  md << "Computing time without figures: " << format_number("%.3f", r.seconds) << " s.\n";
  write_file_atomic(dir + "/report.md", md.str());
  out.commit();
  return md.str();
}

}  // namespace pdilc
