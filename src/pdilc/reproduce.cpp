#include "pdilc/reproduce.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>

#include "pdilc/atomic_file.hpp"
#include "pdilc/gnuplot.hpp"
#include "pdilc/json_util.hpp"

namespace pdilc {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

double reduction(double value, double fb) { return fb > 0.0 ? 100.0 * (1.0 - value / fb) : 0.0; }

void fill_paper(ScenarioOutcome& s) {
  if (s.name == "triangle") {
    s.paper_fb = paper::kTriangleSimFb, s.paper_tdilc = paper::kTriangleSimTdilc, s.paper_pdilc = paper::kTriangleSimPdilc;
    s.paper_source = "Table II (simulation)";
  } else if (s.name == "parabola") {
    s.paper_fb = paper::kParabolaExpFb, s.paper_tdilc = paper::kParabolaExpTdilc, s.paper_pdilc = paper::kParabolaExpPdilc;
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
  };
  std::vector<Job> jobs;
  for (auto& s : result.scenarios) {
    jobs.push_back({&s.trajectory, &s.fb, ControllerKind::fb});
    jobs.push_back({&s.trajectory, &s.tdilc, ControllerKind::tdilc});
    jobs.push_back({&s.trajectory, &s.pdilc, ControllerKind::pdilc});
  }
  std::vector<std::string> errors(jobs.size());
  const auto work = [&](std::size_t i) {
    try {
      const Job& job = jobs[i];
      LearningSettings ls;
      ls.controller = job.kind;
      ls.iterations = rs.iterations;
      ls.q = rs.q;
      ls.lead = rs.lead;
      ls.architecture = rs.architecture;
      job.out->controller = to_string(job.kind);
      job.out->setup = resolve_learning(stage, *job.tr, ls);
      const TrialRunner runner(stage, *job.tr, Integrator::exact);
      job.out->run = run_learning(runner, job.out->setup);
      job.out->estimators = runner.contour().all(job.out->run.last.x.y.data(), job.out->run.last.y.y.data()).rms();
    } catch (const std::exception& e) {
      errors[i] = e.what();
    }
  };
  const int threads = std::max(1, rs.threads);
  std::vector<std::thread> pool;
  std::atomic<std::size_t> next{0};
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      for (std::size_t i = next++; i < jobs.size(); i = next++) work(i);
    });
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (!e.empty()) throw Error(e);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

std::string format_reproduce_table(const ScenarioOutcome& s) {
  std::ostringstream os;
  os << "| " << s.name << " | RMS x [µm] | paper | RMS y [µm] | paper | RMS contour [µm] | paper | contour vs FB | paper | iterations to 5% |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  const auto line = [&](const char* label, const ControllerOutcome& c, const paper::RmsRow& p) {
    const auto& f = c.run.final_record();
    os << "| " << label << " | " << fmt("%.2f", f.rms_x) << " | " << fmt("%.2f", p.x) << " | "
       << fmt("%.2f", f.rms_y) << " | " << fmt("%.2f", p.y) << " | " << fmt("%.2f", f.rms_contour) << " | "
       << fmt("%.2f", p.contour) << " | ";
    if (&c == &s.fb) {
      os << "- | - | - |";
    } else {
      os << fmt("%+.0f%%", -reduction(f.rms_contour, s.fb.run.final_record().rms_contour)) << " | "
         << fmt("%+.0f%%", -reduction(p.contour, s.paper_fb.contour)) << " | "
         << c.run.iterations_to_converge() << (c.run.status == RunStatus::completed ? "" : " (diverged)") << " |";
    }
    os << "\n";
  };
  line("FB", s.fb, s.paper_fb);
  line("FB + TDILC", s.tdilc, s.paper_tdilc);
  line("FB + PDILC", s.pdilc, s.paper_pdilc);
  return os.str();
}

nlohmann::json reproduce_to_json(const ReproduceResult& r) {
  nlohmann::json j;
  for (const auto& s : r.scenarios) {
    nlohmann::json sj;
    for (const char* c : {"fb", "tdilc", "pdilc"}) {
      const auto& o = s.by_name(c);
      const auto& f = o.run.final_record();
      nlohmann::json history = nlohmann::json::array();
      for (const auto& h : o.run.history) history.push_back(h.rms_contour);
      sj[c] = {{"rms_x", f.rms_x},
               {"rms_y", f.rms_y},
               {"rms_contour", f.rms_contour},
               {"iterations", f.iteration},
               {"iterations_to_converge", o.run.iterations_to_converge()},
               {"status", o.run.status == RunStatus::completed ? "completed" : "diverged"},
               {"setup", o.setup.describe()},
               {"rms_contour_history", history},
               {"contour_estimators",
                {{"koren_linear", o.estimators.koren_linear},
                 {"koren_circular", o.estimators.koren_circular},
                 {"yeh_hsu", o.estimators.yeh_hsu}}}};
      if (!o.run.message.empty()) sj[c]["message"] = o.run.message;
    }
    sj["paper"] = {{"source", s.paper_source},
                   {"fb", {{"rms_x", s.paper_fb.x}, {"rms_y", s.paper_fb.y}, {"rms_contour", s.paper_fb.contour}}},
                   {"tdilc", {{"rms_x", s.paper_tdilc.x}, {"rms_y", s.paper_tdilc.y}, {"rms_contour", s.paper_tdilc.contour}}},
                   {"pdilc", {{"rms_x", s.paper_pdilc.x}, {"rms_y", s.paper_pdilc.y}, {"rms_contour", s.paper_pdilc.contour}}}};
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

std::string write_reproduce_report(const Stage& stage, const ReproduceResult& r, const std::string& dir) {
  make_directories(dir);
  std::ostringstream md;
  md << "# pdilc reproduce: the paper's evaluation on the built-in stage\n\n"
     << "Stage: " << stage.description << ", Ts = " << stage.ts_s * 1e3 << " ms. Learning: "
     << r.settings.iterations << " iterations, Q = " << r.settings.q.to_string() << ", lead m = "
     << r.settings.lead << ", " << to_string(r.settings.architecture) << " architecture (Fig. 4), Table 1's gains.\n\n";
  for (const auto& s : r.scenarios) {
    md << "## " << s.name << "\n\n" << s.trajectory.description << "\n\nPaper numbers: " << s.paper_source << ".\n\n"
       << format_reproduce_table(s) << "\n";
    for (const auto* c : {&s.tdilc, &s.pdilc})
      if (c->run.status != RunStatus::completed) md << "- " << c->controller << ": " << c->run.message << "\n";
    md << "\n";
    const std::string base = dir + "/" + s.name;
    // Fig. 5 / 6(b) / 8(b): RMS contour error against iteration.
    PlotSpec conv;
    conv.title = s.name + ": RMS contour error per iteration";
    conv.xlabel = "iteration";
    conv.ylabel = "RMS contour error [µm]";
    conv.series.push_back({iteration_axis(s.tdilc.run), contour_history(s.tdilc.run), "FB + TDILC"});
    conv.series.push_back({iteration_axis(s.pdilc.run), contour_history(s.pdilc.run), "FB + PDILC"});
    conv.series.push_back({{0.0, static_cast<double>(r.settings.iterations)},
                           {s.fb.run.final_record().rms_contour, s.fb.run.final_record().rms_contour},
                           "FB", "lines dt 2 lw 1"});
    plot_to_file(conv, base + "_contour_rms.png");
    // Fig. 6(a) / 8(a): XY path against the reference (last iteration).
    PlotSpec xy;
    xy.title = s.name + ": XY path (last iteration)";
    xy.xlabel = "x [µm]";
    xy.ylabel = "y [µm]";
    xy.series.push_back({s.trajectory.x, s.trajectory.y, "reference", "lines lw 3 lc rgb '#999999'"});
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
        panels[a].series.push_back({s.trajectory.t, e, c == &s.fb ? "FB" : c == &s.tdilc ? "FB + TDILC" : "FB + PDILC", "lines lw 1.5"});
      }
    }
    plot_stack_to_file(panels, base + "_axis_errors.png");
    md << "![RMS contour error per iteration](" << s.name << "_contour_rms.png)\n\n"
       << "![XY path](" << s.name << "_xy.png)\n\n"
       << "![axis errors](" << s.name << "_axis_errors.png)\n\n";
  }
  md << "Computing time without figures: " << fmt("%.3f", r.seconds) << " s.\n";
  write_file_atomic(dir + "/report.md", md.str());
  return md.str();
}

}  // namespace pdilc
