#include "pdilc/tuning/reference_laws.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pdilc/analysis/converged_prediction.hpp"
#include "pdilc/analysis/convergence.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/learning/learning_limit.hpp"

namespace pdilc {
namespace {

std::string fixed(double v, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

AxisLoop linear_loop(const Stage& stage, int a) {
  AxisModel axis = stage.axis(a);
  axis.u_limit.reset();
  axis.friction = Friction{};
  return AxisLoop::from_axis(axis, stage.ts_s, Stage::axis_name(a));
}

ReferenceRow limit_row(const Stage& stage, const TrialRunner& runner, const LearningSetup& setup) {
  ReferenceRow row;
  row.spec = setup.law;
  row.law = setup.model_law[0]->describe();
  if (setup.model_law[1]->describe() != row.law)
    row.law += "; y: " + setup.model_law[1]->describe();
  const Trajectory& tr = runner.trajectory();
  const std::size_t n = tr.size();
  AnalysisOptions o;
  o.spectral_radius = false;  // sigma < 1 (or the structure) certifies rho < 1 cheaply
  for (int a = 0; a < 2; ++a) {
    const AxisLoop loop = linear_loop(stage, a);
    AxisConvergence c = analyze_axis(loop, setup, a, n, o);
    row.sigma[a] = c.norm2;
    if (!c.monotonic) {  // sigma >= 1 can still converge: ask rho (Arnoldi on G and G^T)
      AnalysisOptions full;
      c = analyze_axis(loop, setup, a, n, full);
      if (!c.asymptotically_stable) {
        row.note = std::string("not reached: axis ") + Stage::axis_name(a) +
                   " rho = " + fixed(c.spectral_radius, 6) + " (" + to_string(c.rho_method) +
                   "), sigma = " + fixed(c.norm2, 6);
        return row;
      }
    }
  }
  // The learning limit of the map these laws run (LearningStep, ModelBasedLaw), noise-free.
  Stage quiet = stage;
  for (int a = 0; a < 2; ++a) quiet.axis(a).measurement = Measurement{};
  LearningStep step(TrialRunner(quiet, tr, Integrator::exact), setup);
  LimitOptions lo;
  lo.tolerance = 1e-10;
  lo.max_trial_maps = 2000;
  const LearningLimit lim = converged_limit(step, lo);
  if (!lim.solved) {
    row.note = "not reached: the limit was not found (" + lim.message +
               "; with Q = I the limit is perfect tracking by the loop's unstable inverse)";
    return row;
  }
  row.rms_x = lim.rms_x;
  row.rms_y = lim.rms_y;
  row.rms_contour = lim.rms_contour;
  row.map_residual = lim.residual;
  row.reached = std::isfinite(row.rms_contour);
  if (!row.reached) row.note = "not reached: the trial applying the limit is not finite";
  return row;
}

}  // namespace

void ReferenceSettings::validate() const {
  require(std::isfinite(weight) && weight > 0.0, "reference settings: weight = ", weight,
          ": expected w > 0 [µm^2 per input unit^2]");
  require(std::isfinite(step_fraction) && step_fraction > 0.0 && step_fraction < 1.0,
          "reference settings: step_fraction = ", step_fraction,
          ": expected 0 < fraction < 1 (of 2/||P||^2)");
}

std::vector<ReferenceRow> reference_rows(const Stage& stage, const TrialRunner& runner,
                                         Architecture arch, const QFilterSpec& q,
                                         const ReferenceSettings& rs) {
  rs.validate();
  const Trajectory& tr = runner.trajectory();
  LearningSettings s;
  s.controller = ControllerKind::tdilc;
  s.architecture = arch;
  s.q = q;
  std::vector<ReferenceRow> rows;
  s.law.kind = LawKind::norm_optimal;
  s.law.value[0] = s.law.value[1] = rs.weight;
  rows.push_back(limit_row(stage, runner, resolve_learning(stage, tr, s)));
  // The adjoint step from each axis' own bound 2/||P_N||^2.
  s.law.kind = LawKind::adjoint;
  for (int a = 0; a < 2; ++a) {
    const LoopModel model(linear_loop(stage, a), arch, tr.size());
    const double norm = lifted_loop_norm(model).norm;
    s.law.value[a] = rs.step_fraction * 2.0 / (norm * norm);
  }
  rows.push_back(limit_row(stage, runner, resolve_learning(stage, tr, s)));
  return rows;
}

std::vector<ReferenceRow> tune_reference_rows(const TuneRequest& request, const TuneOutcome& o,
                                              const ReferenceSettings& rs) {
  const Stage& tuned = o.config.stage;
  const TrialRunner runner(tuned, request.trajectory, Integrator::exact);
  return reference_rows(tuned, runner, o.config.learning.architecture, o.config.learning.q, rs);
}

std::string format_reference_rows(const std::vector<ReferenceRow>& rows) {
  std::ostringstream os;
  for (const ReferenceRow& r : rows) {
    os << "| reference: " << r.law << " | ";
    const double sigma = std::max(r.sigma[0], r.sigma[1]);
    if (r.reached)
      os << fixed(r.rms_x, 4) << " | " << fixed(r.rms_y, 4) << " | " << fixed(r.rms_contour, 4)
         << " | limit; "
         << (sigma < 1.0 ? "sigma <= " + fixed(sigma, 6) + " per trial"
                         : "rho < 1, sigma = " + fixed(sigma, 6) + " (not monotonic)")
         << " |\n";
    else
      os << "- | - | - | " << r.note << " |\n";
  }
  return os.str();
}

nlohmann::json reference_rows_to_json(const std::vector<ReferenceRow>& rows) {
  nlohmann::json j = nlohmann::json::array();
  const auto fin = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  for (const ReferenceRow& r : rows) {
    nlohmann::json e{{"law", r.law},
                     {"spec", r.spec.to_string()},
                     {"reached", r.reached},
                     {"sigma", {fin(r.sigma[0]), fin(r.sigma[1])}}};
    if (r.reached) {
      e["rms_x"] = fin(r.rms_x);
      e["rms_y"] = fin(r.rms_y);
      e["rms_contour"] = fin(r.rms_contour);
      e["map_residual"] = fin(r.map_residual);
    } else {
      e["rms_contour"] = nullptr;
      e["note"] = r.note;
    }
    j.push_back(e);
  }
  return j;
}

}  // namespace pdilc
