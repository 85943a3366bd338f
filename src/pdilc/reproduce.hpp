#pragma once
// The paper's evaluation (section IV): the triangle and the parabola, FB, FB+TDILC and FB+PDILC
// with Table 1's gains, on the built-in stage; tables beside the paper's, figures like
// Figs. 5-9, and a report.
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "pdilc/learning_run.hpp"
#include "pdilc/paper_results.hpp"

namespace pdilc {

struct ReproduceSettings {
  int iterations = 200;
  QFilterSpec q;                 // identity: the paper gives no Q
  int lead = 1;                  // eq. (5)'s e(k+1)
  Architecture architecture = Architecture::parallel;  // Fig. 4
  std::vector<std::string> scenarios{"triangle", "parabola"};
  int threads = 2;
};

struct ControllerOutcome {
  std::string controller;        // "fb" | "tdilc" | "pdilc"
  LearningSetup setup;
  LearningRun run;
  ContourRms estimators;         // of the last trial
};

struct ScenarioOutcome {
  std::string name;
  Trajectory trajectory;
  paper::RmsRow paper_fb, paper_tdilc, paper_pdilc;
  std::string paper_source;      // "Table II (simulation)" ...
  ControllerOutcome fb, tdilc, pdilc;
  const ControllerOutcome& by_name(const std::string& c) const;
};

struct ReproduceResult {
  ReproduceSettings settings;
  std::vector<ScenarioOutcome> scenarios;
  double seconds = 0.0;          // computing time without figures [s]
};

// Runs every scenario and controller (in parallel threads when settings.threads > 1).
ReproduceResult run_reproduce(const Stage& stage, const ReproduceSettings& settings);

// Table II / Table IV-style markdown table of one scenario.
std::string format_reproduce_table(const ScenarioOutcome& s);
nlohmann::json reproduce_to_json(const ReproduceResult& r);
// Figures (PNG) and report.md in `dir`; returns the report's markdown.
std::string write_reproduce_report(const Stage& stage, const ReproduceResult& r, const std::string& dir);

}  // namespace pdilc
