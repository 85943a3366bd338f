#include "pdilc/tuning/objective_gradient.hpp"

#include <cmath>

#include "pdilc/base/error.hpp"

namespace pdilc {
namespace {

// dJ/dtheta of one named parameter from the limit's physical partials.
double partial(const LimitPartials& d, const std::string& name) {
  if (name == "q.forget") return d.forgetting;
  if (name == "q.cutoff_hz") return d.cutoff_hz;
  const int axis = name[name.find('.') + 1] == 'x' ? 0 : 1;
  const PidGains& g = name.rfind("fb.", 0) == 0 ? d.feedback[axis] : d.learning[axis];
  const std::string term = name.substr(name.rfind('.') + 1);
  return term == "kp" ? g.kp : term == "ki" ? g.ki : g.kd;
}

}  // namespace

bool objective_gradient_applies(const TuneSettings& s, const ParameterSpace& space,
                                std::string* why) {
  const auto no = [&](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  if (s.objective.kind != ObjectiveKind::converged)
    return no("the gradient is of the converged objective");
  if (s.controller != ControllerKind::tdilc &&
      !(s.controller == ControllerKind::pdilc && s.index == PdilcIndex::commanded))
    return no("the gradient is of TDILC and PDILC with the commanded index");
  if (s.robust) return no("the robust objective is a worst case over plants");
  for (const auto& n : space.free_names())
    if (n == "dx") return no("dx changes the learning grid: no derivative");
  return true;
}

std::vector<double> unit_gradient(const ParameterSpace& space, const TuneCandidate& c,
                                  const LimitPartials& physical) {
  std::vector<double> out;
  for (const auto& p : space.parameters()) {
    if (!p.free) continue;
    const double d = partial(physical, p.name);
    if (p.scale == Scale::log)
      out.push_back(d * candidate_value(c, p.name) * std::log(p.upper / p.lower));
    else
      out.push_back(d * (p.upper - p.lower));
  }
  return out;
}

ObjectiveGradient objective_gradient(const Evaluator& ev, const ParameterSpace& space,
                                     const std::vector<double>& unit, const TuneCandidate& base,
                                     bool u_peak) {
  std::string why;
  require(objective_gradient_applies(ev.settings(), space, &why), "objective gradient: ", why);
  const TuneCandidate c = space.decode(unit, base);
  Stage quiet = ev.stage_with(c);  // the limit is of the noise-free iteration
  for (int a = 0; a < 2; ++a) quiet.axis(a).measurement = Measurement{};
  LearningStep step(TrialRunner(quiet, ev.trajectory(), Integrator::exact),
                    resolve_learning(quiet, ev.trajectory(), ev.learning_settings(c)));
  LimitGradientOptions o;
  o.weight_axes = ev.settings().weight_axes;
  o.u_peak = u_peak;
  ObjectiveGradient out;
  out.limit = limit_gradient(step, o);
  out.objective = out.limit.objective;
  out.gradient = unit_gradient(space, c, out.limit.gradient);
  if (u_peak)
    for (int a = 0; a < 2; ++a)
      out.u_peak_gradient[a] = unit_gradient(space, c, out.limit.u_peak_gradient[a]);
  return out;
}

}  // namespace pdilc
