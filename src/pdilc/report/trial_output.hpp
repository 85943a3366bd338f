#pragma once
// Tables, JSON and CSV files of a learning run (shared by simulate, reproduce, tune, demo).
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "pdilc/learning/learning_run.hpp"

namespace pdilc {

// `iteration RMS x RMS y RMS contour` for a readable subset of iterations (all when few).
std::string format_history_table(const LearningRun& run);
std::string format_estimators(const ContourRms& rms);

nlohmann::json run_to_json(const Stage& stage, const Trajectory& tr, const LearningSetup& setup,
                           const LearningRun& run, const ContourRms& final_estimators);

// DIR/trial_first.csv and DIR/trial_last.csv (per sample: t, per axis r, y, e, u, l, contour),
// DIR/history.csv (per iteration), DIR/learned_x.csv and learned_y.csv (time- or
// position-indexed); the directory written whole or not at all (OutputDirectory: it is
// replaced); units in the header comments.
void write_run_outputs(const std::string& dir, const Stage& stage, const Trajectory& tr,
                       const LearningSetup& setup, const LearningRun& run);
void write_trial_csv(const std::string& path, const Trajectory& tr, const TrialTrace& trace,
                     const ContourErrors* estimators, const std::string& comment);

}  // namespace pdilc
