#pragma once
// The tune report's reference rows: how far a tuned PD-type law is from what the stage model
// permits. The two model-based laws (norm-optimal and adjoint ILC, pdilc/learning/model_law.hpp)
// run with the tuned point's architecture and Q filter, and each is reported at its learning
// limit: the fixed point l_inf = map(l_inf) of its trial-to-trial map, per axis by eq. (24)
// (predict_converged, the analysis' own solution of v_inf = (I - G)^{-1} c), then one trial on the
// scenario's runner that applies l_inf. It is the limit only where learning reaches it: each
// axis' iteration must contract (sigma < 1, or by construction), else the row says "not reached".
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "pdilc/learning/learning_run.hpp"
#include "pdilc/tuning/reference_row.hpp"
#include "pdilc/tuning/tune.hpp"

namespace pdilc {

// The rows for one scenario: norm-optimal and adjoint, with `architecture` and `q` (the tuned
// point's). `runner` runs the scenario's trials (its integrator, its measurement model: the
// limit is computed on the linear model, the trial applying it on the runner). Bad settings throw.
std::vector<ReferenceRow> reference_rows(const Stage& stage, const TrialRunner& runner,
                                         Architecture architecture, const QFilterSpec& q,
                                         const ReferenceSettings& settings = {});

// The rows of a finished tune, for its report: the tuned point's stage (its feedback gains define
// the loop model), architecture and Q filter (Hz in time: PDILC's Q is designed at the nominal
// master speed) on the request's trajectory, exact path (as the tuner runs). run_tune calls it
// (TuneOutcome::references); the tune table shows format_reference_rows(), the JSON
// reference_rows_to_json() as the key "references".
std::vector<ReferenceRow> tune_reference_rows(const TuneRequest& request,
                                              const TuneOutcome& outcome,
                                              const ReferenceSettings& settings = {});

// Markdown table rows (law | RMS x | RMS y | contour RMS | how: "limit; sigma <= S per trial",
// the contraction bound that says how fast learning gets there, or why not reached), and JSON
// [{"law":…, "spec":…, "reached":…, "rms_x":…, "rms_y":…, "rms_contour":… or null, …}].
std::string format_reference_rows(const std::vector<ReferenceRow>& rows);
nlohmann::json reference_rows_to_json(const std::vector<ReferenceRow>& rows);

}  // namespace pdilc
