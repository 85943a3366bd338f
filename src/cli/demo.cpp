#include "demo.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/output_directory.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/compare/compare_report.hpp"
#include "pdilc/export/export_files.hpp"
#include "pdilc/identification/fit_plot.hpp"
#include "pdilc/identification/identify.hpp"
#include "pdilc/identification/log_synthesis.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/report/reproduce.hpp"
#include "pdilc/tuning/tune.hpp"

namespace pdilc {
namespace {

std::string poly(const std::vector<double>& c) {
  std::ostringstream os;
  os << "[";
  for (std::size_t i = 0; i < c.size(); ++i) os << (i ? ", " : "") << format_number("%.5g", c[i]);
  return os.str() + "]";
}

// A time budget typed on the command line [s]: finite and positive.
void require_seconds(double s, const char* option) {
  require(std::isfinite(s) && s > 0.0, option, " ", s, ": expected a time budget > 0 [s]");
}

}  // namespace

void DemoOptions::validate() const {
  constexpr int kMax = LearningSettings::kMaxIterations;
  require(iterations >= 1 && iterations <= kMax, "--iterations ", iterations, ": expected 1..",
          kMax, " learning iterations");
  require(tune_iterations >= 1 && tune_iterations <= kMax, "demo: tune iterations ",
          tune_iterations, ": expected 1..", kMax);
  require(tune_max_evals >= 1, "--tune-max-evals ", tune_max_evals, ": expected >= 1");
  require_seconds(tune_max_time_s, "--tune-max-time");
  require(compare_max_evals >= 1, "--compare-max-evals ", compare_max_evals, ": expected >= 1");
  require_seconds(compare_max_time_s, "--compare-max-time");
}

int run_demo(const std::string& out_dir, std::ostream& out, const DemoOptions& opt) {
  opt.validate();  // before the report directory and any work
  const auto t0 = std::chrono::steady_clock::now();
  OutputDirectory report(out_dir);  // the whole report, or nothing
  const std::string& dir = report.staging();
  const Stage& paper = builtin_paper_stage();
  std::ostringstream md;
  md << "# pdilc demo report\n\nThe main job on the paper's stage (Ling et al., ACC 2016): "
        "identify both axes from "
        "the bundled step-response logs, reproduce the paper's evaluation on the identified "
        "models, tune the gains, "
        "export the tuned configuration. Every number below was computed by this run.\n\n";

  // 1. Identification from the bundled logs (eq. (25)'s plants, 1 kHz, 0.5 % noise).
  md << "## 1. Identification (`pdilc identify`)\n\n| axis | num | den | fit [%] | DC gain | eq. "
        "(25) num | eq. (25) den |\n|---|---|---|---|---|---|---|\n";
  Stage stage = paper;
  stage.name = "identified";
  stage.description = "plants identified from plants/logs/paper_{x,y}_step.csv, gains of Table 1";
  for (int a = 0; a < 2; ++a) {
    const std::string axis = Stage::axis_name(a);
    ident::IdentifyOptions io;
    // One step cannot resolve G_x's second zero (at ~2000 rad/s); the second-order numerator
    // makes Table 1's loop unstable (docs/identification.md), so both axes use m = 1, n = 2.
    io.orders = ident::ModelOrders{1, 2};
    // The bundled log, made from its recipe (byte for byte plants/logs/paper_AXIS_step.csv) and
    // written beside the report: pdilc reads nothing from its source tree.
    const auto recipe = ident::bundled_log_recipe(axis);
    const std::string log_path = dir + "/identify_" + axis + "_step.csv";
    ident::write_io_log(log_path, ident::make_bundled_log(recipe),
                        ident::bundled_log_comment(recipe));
    const auto log = ident::read_io_log(log_path);
    const auto fit = ident::identify(log, io);
    require(fit.usable(), "demo: identifying ", axis, " failed: ", fit.summary());
    ident::plot_fit(log, fit, dir + "/identify_" + axis + ".png");
    stage.axis(a).plant = fit.model;
    stage.axis(a).delay_samples = 0;
    md << "| " << axis << " | " << poly(fit.model.num) << " | " << poly(fit.model.den) << " | "
       << format_number("%.2f", fit.fit_percent) << " | " << format_number("%.4f", fit.dc_gain)
       << " | " << poly(paper.axis(a).plant.num) << " | " << poly(paper.axis(a).plant.den)
       << " |\n";
  }
  md << "\n![x fit](identify_x.png)\n![y fit](identify_y.png)\n\n";
  out << md.str();
  std::ostringstream md2;

  // 2. The paper's evaluation on the identified stage.
  ReproduceSettings rs;
  rs.iterations = opt.iterations;
  const ReproduceResult rep = run_reproduce(stage, rs);
  write_reproduce_report(stage, rep, dir + "/reproduce");
  md2 << "## 2. The paper's evaluation on the identified stage (`pdilc reproduce`)\n\nTable 1's "
         "gains, "
      << rs.iterations
      << " iterations, Q = none, lead 1, parallel architecture (Fig. 4). Details, figures and the "
      << "explanation of every difference from the paper: "
         "[reproduce/report.md](reproduce/report.md).\n\n";
  for (const auto& s : rep.scenarios) {
    md2 << "### " << s.name << " (paper: " << s.paper_source << ")\n\n"
        << format_reproduce_table(s) << "\n";
    if (s.has_variant)
      md2 << "The same gains in the paper-compatible reading (Q = lowpass:2:1):\n\n"
          << format_reproduce_table(s, true) << "\n";
  }
  out << md2.str();
  std::ostringstream md3;

  // 3. Tuning on the triangle.
  TuneRequest req;
  req.stage = stage;
  req.trajectory = make_trajectory("triangle", stage.ts_s);
  req.settings.controller = ControllerKind::pdilc;
  req.settings.iterations = opt.tune_iterations;
  req.settings.max_evals = opt.tune_max_evals;
  req.settings.max_time_s = opt.tune_max_time_s;
  // Lead 1 only: on this stage the whole lead search (1..50) also chooses m = 1, and spreading
  // the demo's small budget over nine leads finds a worse point (docs/tuning.md, "Leads").
  req.settings.leads = {1};
  LearningSettings probe;
  probe.controller = ControllerKind::pdilc;
  req.space = ParameterSpace::defaults(stage, ControllerKind::pdilc,
                                       resolve_learning(stage, req.trajectory, probe).step);
  const TuneOutcome tuned = run_tune(req);
  write_tune_report(req, tuned, dir + "/tune");
  md3 << "## 3. Tuning (`pdilc tune`, PDILC on the triangle)\n\n"
      << format_tune_table(tuned) << "\nTuned: " << tuned.search.best.candidate.describe() << "\n\n"
      << tuned.summary()
      << "\n\nDetails: [tune/report.md](tune/report.md), tuned config `tune/tuned.toml`.\n\n";
  out << md3.str();
  std::string md3_text = md3.str();
  md3.str("");
  std::ostringstream md4;

  // 4. The learning laws compared, each tuned with the same budget, under the conditions where
  // they differ.
  CompareRequest cr;
  cr.stage = stage;
  cr.trajectory = req.trajectory;
  cr.scenario.settings.iterations = opt.tune_iterations;
  cr.scenario.settings.long_run_iterations = 0;
  cr.scenario.settings.max_evals = opt.compare_max_evals;
  cr.scenario.settings.max_time_s = opt.compare_max_time_s;
  cr.scenario.leads = "1";  // as the demo's tune: the small budget is not spread over the leads
  const CompareOutcome cmp = run_compare(cr);
  write_compare_report(cmp, dir + "/compare");
  md3 << "## 4. The learning laws compared (`pdilc compare`, the triangle)\n\nTDILC, PDILC and "
         "CCILC, each tuned to its converged optimum with the same budget ("
      << opt.compare_max_evals << " evaluations each, at most "
      << format_number("%.0f", opt.compare_max_time_s)
      << " s), then evaluated with the table frozen at the limit and after "
      << cr.relearn_iterations << " relearning iterations:\n\n"
      << format_compare_table(cmp) << "\n"
      << cmp.verdict << "\n\nDetails: [compare/report.md](compare/report.md).\n\n";
  out << md3.str();
  md3_text += md3.str();

  // 5. Export of the tuned config to the controllers' formats.
  ExportOptions eo;
  eo.out_dir = dir + "/export";
  eo.name = "pdilc_tuned";
  const ExportReport ex = export_tuned_config(dir + "/tune/tuned.toml", eo);
  md4 << "## 5. Export (`pdilc export tune/tuned.toml --out export`)\n\n";
  for (std::size_t i = 0; i < ex.paths.size(); ++i)
    md4 << "- `" << out_dir << "/" << std::filesystem::relative(ex.paths[i], dir).string()
        << "`: " << ex.descriptions[i] << "\n";
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  md4 << "\nThe whole demo took " << format_number("%.1f", seconds) << " s.\n";
  out << md4.str();
  write_file_atomic(dir + "/report.md", md.str() + md2.str() + md3_text + md4.str());
  report.commit();
  out << "\nwrote " << out_dir << "/report.md\n";
  return 0;
}

}  // namespace pdilc
