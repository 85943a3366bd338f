#pragma once
// `pdilc tune` as a library call: the baseline (the paper's gains in the configuration
// `reproduce` uses), the search, the certification of the best point by the full convergence
// analysis, and the report (table, figures, tuned config, JSON).
#include <atomic>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pdilc/analysis/convergence.hpp"
#include "pdilc/analysis/coupled_convergence.hpp"
#include "pdilc/learning/learning_limit.hpp"
#include "pdilc/tuning/reference_row.hpp"
#include "pdilc/tuning/search.hpp"
#include "pdilc/tuning/search_box.hpp"
#include "pdilc/tuning/tuned_config.hpp"

namespace pdilc {

struct TuneRequest {
  Stage stage;  // nominal plants and the baseline (paper) gains
  Trajectory trajectory;
  TuneSettings settings;
  ParameterSpace space;
  std::vector<Stage> perturbed;  // robust option: perturbed copies of `stage`
  // --robust-stages: more stages (machines of one product line) the tuned controller must
  // suit, in the same worst case as the perturbed plants; each with the sample time of `stage`.
  std::vector<Stage> stages;
};

// The plants one evaluation takes the worst case over: the nominal stage first, then the
// perturbed copies (robust option), then the robust stages. Throws naming the option where the
// robust option has no perturbed plants or a stage's sample time differs.
std::vector<Stage> tune_plants(const TuneRequest& request);

struct TuneOutcome {
  TuneSettings settings;  // as run: with the resolved control-effort bounds
  SearchResult search;
  Evaluation baseline;  // the stage's gains, parallel, Q = lowpass:2:1, m = 1
  Evaluation literal;   // the same with Q = none (the literal reading: never converges)
  LearningRun baseline_run, tuned_run;  // J iterations
  // The converged values: the learning limits (not reached where rho >= 1), and the
  // verification runs until settled (or 20 000 iterations) that check them.
  LearningLimit baseline_limit, tuned_limit;
  LearningRun baseline_verification, tuned_verification;
  // |verification - limit| / limit of the tuned contour RMS, and the warning over 1 %.
  double verification_disagreement() const;
  std::string verification_summary() const;
  // Iterations until the contour RMS stays within 5 % of the limit (nullopt: never).
  static std::optional<int> iterations_to_limit(const LearningRun& run, const LearningLimit& lim);
  // Beyond the budget (TuneSettings::long_run_iterations; empty histories when not run): the
  // same two controllers over the longer run, and what it shows.
  LearningRun baseline_long, tuned_long;
  std::string long_run_summary() const;
  LearningSetup baseline_setup, tuned_setup;
  // What the stage model permits: norm-optimal and adjoint ILC at their learning limits on the
  // tuned point's loop (reference_laws.hpp); a row that could not be computed says why.
  std::vector<ReferenceRow> references;
  // The box the search ended in (the request's, with the bounds widened), what was widened,
  // and the parameters that ended on a bound, each with what stops it there.
  ParameterSpace space;
  std::vector<std::string> widened;
  std::vector<BoundContact> at_bounds;
  // The verification run's worst trial on the way to the limit (contour RMS [µm], iteration)
  // and the tuned loop's feedback-only error (its iteration 0).
  double worst_trial_rms = 0.0;
  int worst_trial = 0;
  double feedback_only_rms = 0.0;
  // Full analysis of the tuned point. Per axis: each axis' own learning; for CCILC that is the
  // iteration with the coupling removed (context only), and `coupled` is the joint iteration of
  // both axes and the coupling, the one that certifies what runs.
  ConvergenceReport certificate;
  std::optional<CoupledConvergence> coupled;
  // sigma < 1 of the iteration that runs (per axis, or CCILC's joint one) and a verification
  // run that did not diverge: never certified for a point that diverges.
  bool certified_monotonic = false;
  bool verification_diverged() const { return tuned_verification.status == RunStatus::diverged; }
  // The trial at which the verification run diverged (0: it did not), and one line naming it.
  int diverged_at_trial() const;
  std::string certification_text() const;
  TunedConfig config;
  double seconds = 0.0;
  std::string summary() const;
};

// The paper's-gains candidate in the paper-compatible reading: the stage's feedback and learning
// gains, parallel, m = 1, Q = lowpass:2:1 (zero-phase Butterworth, 2nd order, 1 Hz).
TuneCandidate baseline_candidate(const Stage& stage);
// The literal reading: the same with Q = none.
TuneCandidate literal_candidate(const Stage& stage);

// Throws pdilc::Error for bad settings, a time budget shorter than one evaluation, or when no
// evaluated point is feasible (naming the constraint).
// `pool`: where the search's evaluations run (null: the settings' threads of this process).
TuneOutcome run_tune(const TuneRequest& request, const std::atomic<bool>* stop = nullptr,
                     const std::function<void(const SearchStatus&)>& progress = {},
                     EvaluationPool* pool = nullptr);

std::string format_tune_table(const TuneOutcome& o);
// The report's first lines (tune_findings.cpp): the requirement, parameters on a bound and what
// stops them, widened bounds, the noise floor, the worst trial on the way to the limit.
std::vector<std::string> tune_findings(const TuneOutcome& o);
nlohmann::json tune_to_json(const TuneOutcome& o);
// report.md, figures and tuned.toml in `dir`, written whole or not at all (OutputDirectory:
// the directory is replaced); returns the markdown.
std::string write_tune_report(const TuneRequest& request, const TuneOutcome& o,
                              const std::string& dir);

// Perturbed copies of a stage within identified standard deviations (num/den per axis; empty
// vectors leave that axis nominal), drawn with a fixed seed; unstable draws are redrawn.
std::vector<Stage> perturbed_stages(const Stage& stage, const std::vector<double> std_num[2],
                                    const std::vector<double> std_den[2], int count, double sigma,
                                    unsigned seed);

}  // namespace pdilc
