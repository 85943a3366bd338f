#include "pdilc/learning/learning_limit.hpp"

#include <cmath>
#include <sstream>

#include "pdilc/base/enum_names.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/text_format.hpp"

namespace pdilc {
namespace {

// ||map(l) - l|| / ||map(l)|| of one axis' table.
double relative_residual(const std::vector<double>& l, const std::vector<double>& g) {
  double d = 0.0, s = 0.0;
  for (std::size_t i = 0; i < l.size(); ++i) {
    d += (g[i] - l[i]) * (g[i] - l[i]);
    s += g[i] * g[i];
  }
  return s > 0.0 ? std::sqrt(d / s) : std::sqrt(d);
}

// The larger axis' relative residual: each axis' table must meet the tolerance.
double relative_residual(const Tables& l, const Tables& g) {
  return std::max(relative_residual(l[0], g[0]), relative_residual(l[1], g[1]));
}

// Per-thread storage of the search, kept between calls: a limit takes milliseconds, and fresh
// megabytes of memory cost page faults comparable to the computation.
struct Scratch {
  Tables x, g, best, next;
  TrialTrace trace, final_trace;
  std::vector<Anderson> acc;  // one per axis
  std::size_t dims[2] = {0, 0};
  AndersonOptions ao;
  void prepare(const LearningStep& step, const LimitOptions& o) {
    const bool same = acc.size() == 2 && dims[0] == step.table_size(0) &&
                      dims[1] == step.table_size(1) && ao.memory == o.anderson.memory &&
                      ao.regularisation == o.anderson.regularisation &&
                      ao.safeguard_growth == o.anderson.safeguard_growth;
    if (!same) {
      dims[0] = step.table_size(0), dims[1] = step.table_size(1), ao = o.anderson;
      acc.clear();
      for (int a = 0; a < 2; ++a) acc.emplace_back(dims[a], o.anderson);
    }
    for (auto& a : acc) a.reset();
    for (int a = 0; a < 2; ++a) {
      x[a].assign(dims[a], 0.0), g[a].resize(dims[a]), next[a].resize(dims[a]);
    }
  }
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// The final trial of the limit, with its per-sample contour error (kept when asked), the
// residual there and the control effort.
void finish(LearningStep& step, const LimitOptions& o, LearningLimit& lim) {
  Scratch& sc = scratch();
  TrialTrace& t = o.keep_trial ? lim.trial : sc.final_trace;
  step.apply(lim.learned, sc.next, t, ContourMode::per_sample);
  ++lim.trial_maps;
  lim.residual = relative_residual(lim.learned, sc.next);
  lim.rms_x = t.rms_x, lim.rms_y = t.rms_y, lim.rms_contour = t.rms_contour;
  for (int a = 0; a < 2; ++a) {
    double peak = 0.0;
    for (double u : (a == 0 ? t.x.u : t.y.u)) peak = std::max(peak, std::abs(u));
    lim.u_peak[a] = peak;
  }
}

// The causal recursion of the header, per axis, from the feedback-only error e0.
void iir_limit(LearningStep& step, const LimitOptions& o, LearningLimit& lim) {
  lim.method = LimitMethod::iir;
  const LearningSetup& s = step.setup();
  TrialTrace& fb = scratch().trace;
  step.run_trial(nullptr, fb, ContourMode::none);
  ++lim.trial_maps;
  const std::size_t N = step.runner().size(), m = static_cast<std::size_t>(s.lead);
  const double q = s.q.scalar();
  lim.learned = step.zero_tables();
  for (int a = 0; a < 2; ++a) {
    const LearnedSignalLoop ss =
        learned_signal_loop(step.runner().axis(a).linear_loop(), s.architecture);
    const std::vector<double> h = ss.impulse_response(m + 1);
    const double ca = s.coeffs[a].a, cb = s.coeffs[a].b;
    // Row vector r = a C A^m + b C A^(m-1).
    Eigen::RowVectorXd cam1 = ss.C;
    for (std::size_t k = 1; k < m; ++k) cam1 = cam1 * ss.A;
    const Eigen::RowVectorXd r = ca * (cam1 * ss.A) + cb * cam1;
    const double den = 1.0 - q + q * ca * h[m];
    const std::vector<double>& e0 = a == 0 ? fb.x.e : fb.y.e;
    std::vector<double>& l = lim.learned[a];
    Eigen::VectorXd xi = Eigen::VectorXd::Zero(ss.A.rows());
    for (std::size_t i = 0; i + m < N; ++i) {
      l[i] = q * (ca * e0[i + m] + cb * e0[i + m - 1] - r.dot(xi)) / den;
      xi = ss.A * xi + ss.B * l[i];
    }
    for (std::size_t i = N - m; i < N; ++i) l[i] = l[N - 1 - m];
  }
  for (int a = 0; a < 2; ++a)
    for (double v : lim.learned[a])
      if (!std::isfinite(v)) {
        lim.message = "the recursion overflowed (the limit is unbounded)";
        return;
      }
  try {
    finish(step, o, lim);
  } catch (const Error& e) {
    lim.message = std::string("the trial applying the limit failed: ") + e.what();
    return;
  }
  lim.solved = lim.residual <= std::max(o.tolerance, 1e-10);
  if (!lim.solved)
    lim.message = "the recursion's fixed point has residual " + format_number("%.3g", lim.residual);
}

// Anderson acceleration of the map, one accelerator per axis' table (their least-squares
// problems are independent; PDILC's slave sees the master only through the trial). An axis whose
// table has converged (residual below a tenth of the tolerance) takes plain steps, which cost
// nothing beyond the trial.
void anderson_limit(LearningStep& step, const LimitOptions& o, const Tables* start,
                    LearningLimit& lim) {
  lim.method = LimitMethod::anderson;
  Scratch& sc = scratch();
  sc.prepare(step, o);
  Tables& x = sc.x;
  if (start) x = *start;
  double best_r = INFINITY;
  for (int k = 0; k < o.max_trial_maps; ++k) {
    try {
      step.apply(x, sc.g, sc.trace, ContourMode::none);
    } catch (const Error& e) {
      lim.message = std::string("a trial diverged while searching the limit: ") + e.what();
      break;
    }
    ++lim.trial_maps;
    const double ra = relative_residual(x[0], sc.g[0]), rb = relative_residual(x[1], sc.g[1]);
    const double r = std::max(ra, rb);
    if (!std::isfinite(r)) {
      lim.message = "the map produced a non-finite table";
      break;
    }
    if (r < best_r) best_r = r, sc.best = x;
    if (r <= o.tolerance) break;
    for (int a = 0; a < 2; ++a) {
      if ((a == 0 ? ra : rb) < 0.1 * o.tolerance) {
        x[a].swap(sc.g[a]);
        continue;
      }
      sc.acc[a].step(x[a], sc.g[a], sc.next[a]);
      x[a].swap(sc.next[a]);
    }
  }
  for (const auto& a : sc.acc) lim.restarts += a.restarts();
  if (!std::isfinite(best_r)) return;
  lim.learned = sc.best;
  try {
    finish(step, o, lim);
  } catch (const Error& e) {
    lim.message = std::string("the trial applying the limit failed: ") + e.what();
    return;
  }
  lim.solved = lim.residual <= o.tolerance * 1.0000001;
  if (!lim.solved && lim.message.empty())
    lim.message = "residual " + format_number("%.3g", lim.residual) + " after " +
                  std::to_string(lim.trial_maps) + " trial maps (tolerance " +
                  format_number("%.3g", o.tolerance) + ")";
}

}  // namespace

void LimitOptions::validate() const {
  anderson.validate();
  require(std::isfinite(tolerance) && tolerance > 0.0 && tolerance < 1.0, "limit tolerance ",
          tolerance, ": expected 0 < tolerance < 1");
  require(max_trial_maps >= 1, "limit max_trial_maps ", max_trial_maps, ": expected >= 1");
}

const char* to_string(LimitMethod m) {
  static constexpr EnumName<LimitMethod> kNames[] = {{LimitMethod::iir, "iir"},
                                                     {LimitMethod::anderson, "anderson"}};
  return enum_name(kNames, m);
}

bool limit_has_recursion(const LearningStep& step) {
  const LearningSetup& s = step.setup();
  if (s.controller != ControllerKind::tdilc || !s.q.is_scalar()) return false;
  if (!dynamic_cast<const PdTypeLaw*>(&step.law())) return false;
  for (int a = 0; a < 2; ++a) {
    if (step.runner().axis(a).integrator() != Integrator::exact) return false;
    const auto h = learned_signal_loop(step.runner().axis(a).linear_loop(), s.architecture)
                       .impulse_response(static_cast<std::size_t>(s.lead));
    for (std::size_t k = 1; k < h.size(); ++k)  // h(1..m-1) = 0: a lower-triangular iteration
      if (h[k] != 0.0) return false;
  }
  return true;
}

LearningLimit converged_limit(LearningStep& step, const LimitOptions& o, const Tables* start) {
  o.validate();
  for (int a = 0; a < 2; ++a) {
    require(!step.runner().axis(a).axis().measurement.active(), "learning limit: axis ",
            Stage::axis_name(a),
            " has a measurement model: the limit is of the noise-free iteration (build the "
            "runner from the stage without it)");
    if (start)
      require((*start)[a].size() == step.table_size(a), "learning limit: start table ",
              Stage::axis_name(a), " has ", (*start)[a].size(), " entries: expected ",
              step.table_size(a));
  }
  LearningLimit lim;
  if (o.allow_iir && limit_has_recursion(step))
    iir_limit(step, o, lim);
  else
    anderson_limit(step, o, start, lim);
  return lim;
}

std::string LearningLimit::summary() const {
  std::ostringstream os;
  const auto g4 = [](double v) { return format_number("%.4g", v); };
  if (rho && !(*rho < 1.0)) {
    os << "not reached (rho = " << format_number("%.6g", *rho) << ")";
    return os.str();
  }
  if (!solved) {
    os << "not found: " << message;
    return os.str();
  }
  os << "contour " << g4(rms_contour) << " µm (x " << g4(rms_x) << ", y " << g4(rms_y)
     << " µm), residual " << format_number("%.2g", residual) << " after " << trial_maps
     << " trial maps (" << to_string(method) << ")";
  if (!rho) os << "; rho not checked";
  return os.str();
}

}  // namespace pdilc
