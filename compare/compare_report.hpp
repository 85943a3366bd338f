#pragma once
// The report of `pdilc compare`: its table (markdown), JSON document and report directory
// (report.md with the table, the verdict and a figure of the contour RMS per condition and
// learner), written whole or not at all.
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "pdilc/compare/comparison.hpp"

namespace pdilc {

// Rows: learner; columns: its converged contour RMS as tuned, then frozen / relearned contour
// RMS per condition [µm]; excluded learners with their reason. The tuned gains follow, one
// line each.
std::string format_compare_table(const CompareOutcome& o);

// {"scenario", "conditions", "master_peak_u", "learners": {NAME: {"tuned", "reason", "gains",
// "converged_rms_contour", "conditions": {LABEL: {"frozen": {"rms_x", "rms_y", "rms_contour"},
// "relearned": {...}}}}}, "verdict", "seconds"}; every number finite (throws otherwise).
nlohmann::json compare_to_json(const CompareOutcome& o);

// report.md and compare_contour_rms.png in `dir` (replaced whole); returns the markdown.
std::string write_compare_report(const CompareOutcome& o, const std::string& dir);

}  // namespace pdilc
