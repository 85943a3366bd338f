#pragma once
// The learning log `pdilc learn` keeps beside the next config (learning_log.csv in its folder):
// one row per measured trial, accepted or refused, so that the learning curve (measured contour
// RMS trial after trial, next to what the model predicted) can be watched and plotted, and the
// safety rules can compare a trial with the ones before it.
#include <string>
#include <vector>

namespace pdilc {

struct LearningLogRow {
  int trial = 0;                        // 1, 2, ... in the order learned
  bool accepted = false;                // false: the update was refused (no next table written)
  double rms_x = 0.0, rms_y = 0.0;      // measured tracking error RMS of the trial [µm]
  double rms_contour = 0.0;             // measured exact contour error RMS [µm]
  double predicted_contour = 0.0;       // the model's contour RMS for the table applied [µm]
  double table_peak = 0.0;              // peak |entry| of the table applied (0: feedback only)
  double table_change = 0.0;            // peak |next - applied| (0 when refused)
  double next_predicted_contour = 0.0;  // the model's contour RMS for the next table [µm]
};

// The log's file name, in the folder of the config `next_config` that `pdilc learn` writes.
std::string learning_log_path(const std::string& next_config);

// An absent file is an empty log; a malformed one throws naming the file, line and column.
std::vector<LearningLogRow> read_learning_log(const std::string& path);
// Appends `row` (its trial number set to the next one) by rewriting the log atomically.
void append_learning_log(const std::string& path, LearningLogRow row);

// The last accepted trial (nullptr: none) and the last measured feedback-only trial
// (table_peak == 0; nullptr: none).
const LearningLogRow* last_accepted(const std::vector<LearningLogRow>& log);
const LearningLogRow* last_feedback_only(const std::vector<LearningLogRow>& log);

// The table `pdilc learn --log` prints: one line per trial.
std::string format_learning_log(const std::vector<LearningLogRow>& log);
// The learning curve (measured and predicted contour RMS per trial, log scale) into `path`
// (.png or .svg) through gnuplot.
void plot_learning_log(const std::vector<LearningLogRow>& log, const std::string& path);

}  // namespace pdilc
