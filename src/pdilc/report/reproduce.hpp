#pragma once
// The paper's evaluation (section IV): the triangle and the parabola, FB, FB+TDILC and FB+PDILC
// with Table 1's gains, on the built-in stage; tables beside the paper's, figures like
// Figs. 5-9, and a report.
#include <nlohmann/json_fwd.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "pdilc/analysis/convergence.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/report/paper_results.hpp"

namespace pdilc {

struct ReproduceSettings {
  int iterations = 200;
  QFilterSpec q;                                       // identity: the paper gives no Q
  int lead = 1;                                        // eq. (5)'s e(k+1)
  Architecture architecture = Architecture::parallel;  // Fig. 4
  std::vector<std::string> scenarios{"triangle", "parabola"};
  int threads = 2;
  // A second run of both learning controllers with this Q (none: skip). The default is the
  // paper-compatible reading of its unspecified "filter": a zero-phase 2nd-order low-pass at
  // 1 Hz, with which Table 1's gains converge (the literal reading, Q = none, does not).
  std::string variant_q = "lowpass:2:1";
  bool analysis = true;  // the convergence analysis of every learning run
};

struct ControllerOutcome {
  std::string controller;  // "fb" | "tdilc" | "pdilc"
  LearningSetup setup;
  LearningRun run;
  ContourRms estimators;  // of the last trial
  bool analysed = false;
  ConvergenceReport convergence;  // eq. (23), sigma, frequency bound of this setup
};

struct ScenarioOutcome {
  std::string name;
  Trajectory trajectory;
  paper::RmsRow paper_fb, paper_tdilc, paper_pdilc;
  std::string paper_source;  // "Table II (simulation)" ...
  ControllerOutcome fb, tdilc, pdilc;
  ControllerOutcome variant_tdilc, variant_pdilc;  // with ReproduceSettings::variant_q
  bool has_variant = false;
  // The PDILC runs above are the paper's reading (the pinned position table looked up at the
  // measured master, eqs. (16)-(20)); this one is pdilc's default (the rests learned in time,
  // the slave looked up at the commanded master), with the variant's Q where there is one.
  ControllerOutcome default_pdilc;
  const ControllerOutcome& by_name(const std::string& c) const;
};

struct ReproduceResult {
  ReproduceSettings settings;
  std::vector<ScenarioOutcome> scenarios;
  double seconds = 0.0;  // computing time without figures [s]
};

// Runs every scenario and controller (in parallel threads when settings.threads > 1).
ReproduceResult run_reproduce(const Stage& stage, const ReproduceSettings& settings);

// Table II / Table IV-style markdown table of one scenario (variant: the runs with variant_q).
std::string format_reproduce_table(const ScenarioOutcome& s, bool variant = false);
// The convergence numbers of the scenario's learning runs, one row per controller and axis.
std::string format_convergence_table(const ScenarioOutcome& s);
nlohmann::json reproduce_to_json(const ReproduceResult& r);
// Figures (PNG) and report.md in `dir`, written whole or not at all (OutputDirectory: the
// directory is replaced); returns the report's markdown.
std::string write_reproduce_report(const Stage& stage, const ReproduceResult& r,
                                   const std::string& dir);

}  // namespace pdilc
