#include "pdilc/analysis/remedies.hpp"

#include <cmath>
#include <functional>
#include <iomanip>
#include <sstream>

#include "pdilc/analysis/frequency_bound.hpp"

namespace pdilc {
namespace {

// A cutoff rounded to 3 significant digits, as it would be typed on the command line.
double rounded3(double v) {
  std::ostringstream os;
  os << std::setprecision(3) << v;
  return std::stod(os.str());
}

}  // namespace

ConvergenceRemedies find_remedies(const AxisConvergence& r, const AxisLoop& loop,
                                  const LearningSetup& setup) {
  ConvergenceRemedies out;
  if (!r.feedback_stable) return out;
  out.evaluated = true;
  const LearnedSignalLoop ss = learned_signal_loop(loop, setup.architecture);
  const int m = r.lead;
  const std::vector<double> h = ss.impulse_response(std::max<std::size_t>(
      std::min<std::size_t>(r.samples, 4096), static_cast<std::size_t>(m) + 2));
  const double rate_hz = r.position_domain ? setup.grid_rate_hz() : 1.0 / loop.plant.ts_s;
  const double rsteps = 1.0 / (rate_hz * loop.plant.ts_s);
  LtiEquivalent lti(ss, rsteps, r.feedback_pole_radius, static_cast<std::size_t>(m) + 2);
  const FrequencyData fd = frequency_grid(lti, 2048, rate_hz);

  const double a = r.a, b = r.b, q = r.q_dc;
  const QFilter& Q = setup.q;
  const bool scalar_q = Q.is_scalar();
  const std::function<double(double)> qm = [&](double t) { return std::abs(Q.response(t)); };
  const std::function<double(double)> one = [](double) { return 1.0; };
  out.raw_bound = fd.bound(one, a, b, m);

  if (scalar_q && r.triangular) {
    const double dmax = r.spectral_radius / std::max(q, 1e-300);  // max |1 - a d|
    if (dmax > 0.0) {
      out.forget_rho = 1.0 / dmax;
      if (out.raw_bound > 0.0) out.forget_bound = 1.0 / out.raw_bound;
    }
  }
  if (r.triangular && a != 0.0) {
    out.reversed = true;
    out.reversed_rho =
        r.position_domain
            ? q * std::max(std::abs(1.0 + a * r.lead_diag_min), std::abs(1.0 + a * r.lead_diag_max))
            : q * std::abs(1.0 + a * r.markov_at_lead + b * (m >= 2 ? h[m - 1] : 0.0));
    out.reversed_bound = fd.bound(scalar_q ? one : qm, -a, -b, m) * (scalar_q ? q : 1.0);
  }
  out.other_architecture =
      setup.architecture == Architecture::parallel ? Architecture::serial : Architecture::parallel;
  out.other_markov_at_lead =
      learned_signal_loop(loop, out.other_architecture)
          .impulse_response(static_cast<std::size_t>(m) + 1)[static_cast<std::size_t>(m)];
  if (!r.position_domain && r.markov_at_lead <= 0.0) {
    for (std::size_t k = static_cast<std::size_t>(m) + 1; k < h.size() && k + 1 < r.dimension; ++k)
      if (h[k] > 0.0 && h[k - 1] <= 0.0) {
        out.positive_lead = static_cast<int>(k);
        out.positive_lead_bound = fd.bound(qm, a, b, out.positive_lead);
        break;
      }
  }
  // Low-pass Q. At zero frequency |Q(1) (1 - L(1) H(1))| = |1 - L(1) H(1)|, whatever the
  // low-pass.
  out.h_dc = std::abs(fd.H.front());
  out.unit_dc = std::abs(std::abs(1.0 - (a + b) * fd.H.front()) - 1.0) <= 1e-9;
  for (std::size_t i = 0; i < fd.theta.size(); ++i)
    if (std::abs(1.0 - learning_symbol(a, b, m, fd.theta[i]) * fd.H[i]) > 1.0 + 1e-12) {
      out.first_above_hz = fd.hz(fd.theta[i]);
      break;
    }
  if (!out.unit_dc && out.first_above_hz >= 0.0) {
    double best = 1e300;
    for (int order : {1, 2, 4})
      for (double scale : {0.1, 0.5, 2.0}) {
        QFilterSpec sp;
        sp.kind = QFilterSpec::Kind::lowpass, sp.order = order;
        sp.cutoff_hz = rounded3(scale * out.first_above_hz);
        if (!(sp.cutoff_hz > 0.0 && sp.cutoff_hz < fd.rate_hz / 2.0)) continue;
        const QFilter lp(sp, fd.rate_hz);
        const double f = fd.bound([&](double t) { return std::abs(lp.response(t)); }, a, b, m);
        if (f < best) best = f, out.best_lowpass = sp.to_string(), out.best_lowpass_bound = f;
      }
  }
  return out;
}

}  // namespace pdilc
