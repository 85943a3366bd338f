#include "pdilc/tuning/parameter_space.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "pdilc/base/constants.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/tuning/search_box.hpp"

namespace pdilc {
namespace {

const char* kNames[] = {"fb.x.kp",    "fb.x.ki",    "fb.x.kd",    "fb.y.kp",     "fb.y.ki",
                        "fb.y.kd",    "learn.x.kp", "learn.x.ki", "learn.x.kd",  "learn.y.kp",
                        "learn.y.ki", "learn.y.kd", "q.forget",   "q.cutoff_hz", "dx"};

double parse_number(const std::string& text, const std::string& option) {
  const auto v = finite_number_from_text(text);
  if (!v) fail(option, ": \"", text, "\" is not a number");
  return *v;
}

PidGains& gains_of(TuneCandidate& c, const std::string& name) {
  if (name.rfind("learn.c.", 0) == 0) {
    if (!c.contour) c.contour = PidGains{0.0, 0.0, 0.0};
    return *c.contour;
  }
  const int axis = name[name.find('.') + 1] == 'x' ? 0 : 1;
  return name.rfind("fb.", 0) == 0 ? c.feedback[axis] : c.learning[axis];
}

}  // namespace

double candidate_value(const TuneCandidate& c, const std::string& name) {
  if (name == "q.forget") return c.q_forgetting;
  if (name == "q.cutoff_hz") return c.q_cutoff_hz;
  if (name == "dx") return c.dx_um ? *c.dx_um : 0.0;
  if (name.rfind("learn.c.", 0) == 0 && !c.contour) return 0.0;
  const PidGains& g = gains_of(const_cast<TuneCandidate&>(c), name);
  const std::string term = name.substr(name.rfind('.') + 1);
  return term == "kp" ? g.kp : term == "ki" ? g.ki : g.kd;
}

void set_candidate_value(TuneCandidate& c, const std::string& name, double v) {
  if (name == "q.forget")
    c.q_forgetting = v;
  else if (name == "q.cutoff_hz")
    c.q_cutoff_hz = v;
  else if (name == "dx")
    c.dx_um = v > 0.0 ? std::optional<double>(v) : std::nullopt;
  else {
    PidGains& g = gains_of(c, name);
    const std::string term = name.substr(name.rfind('.') + 1);
    (term == "kp" ? g.kp : term == "ki" ? g.ki : g.kd) = v;
  }
}

ParameterSpace ParameterSpace::defaults(const Stage& stage, ControllerKind controller,
                                        double step) {
  ParameterSpace s;
  for (const char* n : kNames) s.params_.push_back({n});
  // Scaled to the stage (search_box.hpp): two decades either side of the starting PID, and the
  // learning gains up to where |a H| = 2 at H's peak, so that the constraints (Ms, sigma, the
  // effort bound), not the box, stop the optimum; a bound it still touches is widened after the
  // search (TuneSettings::expand_box).
  const BoxScales scales = box_scales(stage);
  // Learning kd: the D term's gain on the grid is (kd / h) |e^{j theta} - 1| ~ (kd / h) theta,
  // so it reaches the kp bound l at the lowest learning bandwidth the box allows (Q's lowest
  // cutoff kQLow, theta = 2 pi kQLow Ts) when kd = l h / theta. A box of l h (the D term at
  // Nyquist) stopped optimums that learn by the error's derivative (measured: kd 1.28 at a
  // 4.6 Hz Q on the triangle, 190 times l h).
  constexpr double kQLow = 0.5, kQHigh = 200.0;  // the cutoff's box [Hz]
  const double kd_span = step * std::max(1.0, 1.0 / (2.0 * kPi * kQLow * stage.ts_s));
  for (int a = 0; a < 2; ++a) {
    const std::string ax = Stage::axis_name(a);
    const AxisModel& axis = stage.axis(a);
    const PidGains& g = scales.feedback[a];
    s.set_free("fb." + ax + ".kp", g.kp / 100.0, g.kp * 100.0, Scale::log);
    s.set_free("fb." + ax + ".ki", g.ki / 100.0, g.ki * 100.0, Scale::log);
    s.set_free("fb." + ax + ".kd", g.kd / 100.0, g.kd * 100.0, Scale::log);
    // Learning gains: either sign (a non-minimum-phase loop can need a < 0), eq. (20).
    const double l = scales.learning[a];
    s.set_free("learn." + ax + ".kp", -l, l, Scale::linear);
    s.set_fixed("learn." + ax + ".ki", axis.learning.ki);
    s.set_free("learn." + ax + ".kd", -l * kd_span, l * kd_span, Scale::linear);
  }
  // Q: a zero-phase low-pass whose cutoff is searched, scaled by its DC gain q.forget (Q = q F^T
  // F), fixed at 1 by default: a DC gain below 1 leaves part of the slow error unlearned (on a
  // long path with a cruise, most of the error: docs/convergence.md, section 12), and the
  // monotonic constraint's margin applies to the band away from DC, which a unit DC gain can
  // meet at any trial length. `--free q.forget=LO:HI` searches it, with or without the low-pass.
  s.set_fixed("q.forget", 1.0);
  s.set_free("q.cutoff_hz", kQLow, kQHigh, Scale::log);
  s.set_fixed("dx", 0.0);
  if (controller == ControllerKind::ccilc) {
    // The contour learning gains of eq. (C3), on the learning gains' ranges (h = Ts); ki fixed
    // at the axes' mean, which is also the default when they are not set.
    for (const char* n : {"learn.c.kp", "learn.c.ki", "learn.c.kd"}) s.params_.push_back({n});
    const double l = std::min(scales.learning[0], scales.learning[1]);
    s.set_free("learn.c.kp", -l, l, Scale::linear);
    s.set_fixed("learn.c.ki", 0.5 * (stage.x.learning.ki + stage.y.learning.ki));
    s.set_free("learn.c.kd", -l * kd_span, l * kd_span, Scale::linear);
  }
  return s;
}

ParameterDef& ParameterSpace::find(const std::string& name, const std::string& option) {
  for (auto& p : params_)
    if (p.name == name) return p;
  std::string list;
  for (const auto& p : params_) list += (list.empty() ? "" : ", ") + p.name;
  fail(option, ": unknown parameter \"", name, "\" (expected one of: ", list, ")");
}

const ParameterDef& ParameterSpace::get(const std::string& name) const {
  return const_cast<ParameterSpace*>(this)->find(name, "parameter");
}

void ParameterSpace::set_free(const std::string& name, double lower, double upper, Scale scale) {
  ParameterDef& p = find(name, "--free");
  require(std::isfinite(lower) && std::isfinite(upper), "--free ", name, ": bounds must be finite");
  require(lower <= upper, "--free ", name, "=", lower, ":", upper, ": lower bound > upper bound");
  if (scale == Scale::log)
    require(lower > 0.0, "--free ", name, "=", lower, ":", upper,
            ":log: a log scale needs bounds > 0");
  p.free = true, p.lower = lower, p.upper = upper, p.scale = scale;
  p.value = scale == Scale::log ? std::sqrt(lower * upper) : 0.5 * (lower + upper);
}

void ParameterSpace::set_fixed(const std::string& name, double value) {
  ParameterDef& p = find(name, "--fix");
  require(std::isfinite(value), "--fix ", name, ": value must be finite");
  p.free = false, p.value = value;
}

void ParameterSpace::apply(const std::string& a, const std::string& option) {
  const auto eq = a.find('=');
  require(eq != std::string::npos && eq > 0, option, " ", a,
          ": expected NAME=LO:HI[:log] or NAME=VALUE");
  const std::string name = a.substr(0, eq), rest = a.substr(eq + 1);
  find(name, option);
  std::vector<std::string> parts;
  std::istringstream is(rest);
  std::string part;
  while (std::getline(is, part, ':')) parts.push_back(part);
  if (parts.size() == 1) {
    set_fixed(name, parse_number(parts[0], option + " " + a));
  } else if (parts.size() == 2 || (parts.size() == 3 && (parts[2] == "log" || parts[2] == "lin"))) {
    const double lo = parse_number(parts[0], option + " " + a),
                 hi = parse_number(parts[1], option + " " + a);
    require(lo <= hi, option, " ", a, ": lower bound ", lo, " > upper bound ", hi);
    set_free(name, lo, hi, parts.size() == 3 && parts[2] == "log" ? Scale::log : Scale::linear);
  } else {
    fail(option, " ", a, ": expected NAME=LO:HI[:log] or NAME=VALUE");
  }
}

void ParameterSpace::check_free_parameters() const {
  // Q's DC gain: a Q that amplifies (q > 1) or vanishes (q <= 0) is no Q filter.
  const ParameterDef& f = get("q.forget");
  if (f.free)
    require(f.lower > 0.0 && f.upper <= 1.0, "--free q.forget=", f.lower, ":", f.upper,
            ": the forgetting factor (Q's DC gain) is physical in (0, 1]: expected 0 < LO <= HI "
            "<= 1");
  else
    require(f.value > 0.0 && f.value <= 1.0, "--fix q.forget=", f.value,
            ": the forgetting factor (Q's DC gain) is physical in (0, 1]: expected 0 < F <= 1");
}

std::size_t ParameterSpace::dimension() const {
  std::size_t n = 0;
  for (const auto& p : params_) n += p.free;
  return n;
}

std::vector<std::string> ParameterSpace::free_names() const {
  std::vector<std::string> v;
  for (const auto& p : params_)
    if (p.free) v.push_back(p.name);
  return v;
}

TuneCandidate ParameterSpace::decode(const std::vector<double>& unit,
                                     const TuneCandidate& base) const {
  require(unit.size() == dimension(), "decode: expected ", dimension(), " coordinates, got ",
          unit.size());
  TuneCandidate c = base;
  std::size_t i = 0;
  for (const auto& p : params_) {
    double v = p.value;
    if (p.free) {
      const double u = std::min(1.0, std::max(0.0, unit[i++]));  // NLopt's COBYLA may step outside
      v = p.scale == Scale::log ? p.lower * std::pow(p.upper / p.lower, u)
                                : p.lower + u * (p.upper - p.lower);
    }
    set_candidate_value(c, p.name, v);
  }
  return c;
}

std::vector<double> ParameterSpace::encode(const TuneCandidate& c) const {
  std::vector<double> u;
  for (const auto& p : params_) {
    if (!p.free) continue;
    const double v = candidate_value(c, p.name);
    double x = 0.5;
    if (p.upper > p.lower) {
      if (p.scale == Scale::log)
        x = v > 0.0 ? std::log(v / p.lower) / std::log(p.upper / p.lower) : 0.0;
      else
        x = (v - p.lower) / (p.upper - p.lower);
    }
    u.push_back(std::min(1.0, std::max(0.0, x)));
  }
  return u;
}

std::string ParameterSpace::describe() const {
  std::ostringstream os;
  os.precision(6);
  for (const auto& p : params_) {
    os << "  " << p.name << ": ";
    if (p.free)
      os << "free in [" << p.lower << ", " << p.upper << "]"
         << (p.scale == Scale::log ? " (log)" : "");
    else
      os << "fixed at " << p.value;
    os << "\n";
  }
  return os.str();
}

}  // namespace pdilc
