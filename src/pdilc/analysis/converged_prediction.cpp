#include "pdilc/analysis/converged_prediction.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "pdilc/base/error.hpp"

namespace pdilc {

double reachability_rho(const ConvergenceReport& report) {
  double rho = 0.0;
  for (const AxisConvergence& a : report.axes) {
    if (!a.feedback_stable) return INFINITY;
    const double r = a.rho_reliable ? a.spectral_radius : a.norm2 * (1.0 + a.norm2_rel_accuracy);
    rho = std::max(rho, r);
  }
  return rho;
}

ConvergedPrediction predict_converged(const TrialRunner& runner, const LearningSetup& setup,
                                      const ConvergenceReport* report,
                                      const LimitOptions& options) {
  LearningStep step(runner, setup);
  ConvergedPrediction p;
  p.limit = converged_limit(step, options);
  if (report) p.limit.rho = reachability_rho(*report);
  TrialTrace fb;
  step.run_trial(nullptr, fb, ContourMode::none);
  for (int a = 0; a < 2; ++a) {
    AxisPrediction& ap = p.axes[a];
    const AxisTrace& t0 = a == 0 ? fb.x : fb.y;
    const AxisTrace& t = a == 0 ? p.limit.trial.x : p.limit.trial.y;
    ap.error0 = t0.e;
    ap.rms_error0 = t0.error_rms;
    if (!p.limit.solved) continue;
    ap.error = t.e;
    ap.learned_time = t.l;
    ap.rms_error = t.error_rms;
  }
  return p;
}

std::string ConvergedPrediction::summary(int axis) const {
  std::ostringstream os;
  const AxisPrediction& a = axes[axis];
  os << std::setprecision(5) << "eq. (24): RMS error " << a.rms_error0 << " µm (feedback only) -> ";
  if (limit.reached())
    os << a.rms_error << " µm (converged)";
  else if (limit.solved)
    os << a.rms_error << " µm at the fixed point, " << limit.summary();
  else
    os << limit.summary();
  return os.str();
}

}  // namespace pdilc
