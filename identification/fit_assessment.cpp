#include "pdilc/identification/fit_assessment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "pdilc/base/text_format.hpp"
#include "pdilc/identification/order_selection.hpp"

namespace pdilc::ident {

double fit_percent(const std::vector<double>& y, const std::vector<double>& yhat) {
  double mean = 0.0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  double e = 0.0, d = 0.0;
  for (size_t k = 0; k < y.size(); ++k) {
    e += (y[k] - yhat[k]) * (y[k] - yhat[k]);
    d += (y[k] - mean) * (y[k] - mean);
  }
  return 100.0 * (1.0 - std::sqrt(e) / std::sqrt(d));
}

std::string stability_problem(const std::vector<std::complex<double>>& poles, double T) {
  std::vector<std::complex<double>> integrating, undamped, unstable;
  for (const auto& p : poles) {
    if (std::abs(p) * T < 0.05)
      integrating.push_back(p);
    else if (p.real() > 0.0)
      unstable.push_back(p);
    else if (-p.real() * T < 0.05)
      undamped.push_back(p);
  }
  std::string s;
  if (!unstable.empty())
    s = "the fit has unstable poles " + format_complex_list(unstable, 5) + " rad/s";
  if (!undamped.empty()) {
    const auto& p = undamped.front();
    s += std::string(s.empty() ? "" : "; ") + "the fit drove the damping of the poles " +
         format_complex_list(undamped, 5) + " rad/s to zero (damping ratio " +
         significant(-p.real() / std::abs(p), 3) + ", decay time " +
         significant(-1.0 / p.real(), 4) + " s against a " + significant(T, 4) +
         " s log): undamped as far as the log can tell (a resonance lighter than the log resolves, "
         "or an oscillating plant)";
  }
  if (!integrating.empty())
    s += std::string(s.empty() ? "" : "; ") + "the fit drove a pole to s = 0 (" +
         format_complex_list(integrating, 4) +
         " rad/s, time constant beyond 20 log lengths): the " +
         "log looks like an integrating plant, or is too short to show it settle";
  return s;
}

FitReport assess_fit(const IoLog& log, const AssessmentContext& ctx, const OrderFit& of) {
  const CeresFitResult& fit = of.fit;
  FitReport r;
  r.source = log.name;
  r.ts_s = log.ts_s;
  r.samples = log.size();
  r.orders = fit.layout.orders;
  r.delay_mode = ctx.delay_mode;
  r.criterion = ctx.criterion;
  r.iterations = fit.iterations;
  r.starts = of.refined;
  r.start_origin = of.origin;
  r.feedthrough = fit.layout.feedthrough;
  r.initial_state_estimated = fit.layout.initial_state;
  r.initial_state_reason = ctx.initial_state_reason;
  r.warnings = log.warnings;
  const PhysicalModel pm =
      physical_model(fit.layout, fit.theta.data(), fit.w_s, fit.fixed_delay_samples);
  r.model = pm.tf;
  r.offset = pm.offset;
  r.delay_s = pm.delay_samples * log.ts_s;
  r.initial_output = pm.initial_output;
  r.parameters = fit.layout.size();
  r.fitted = predicted_output(log, fit);
  r.sse = 0.0;
  for (size_t k = 0; k < log.size(); ++k)
    r.sse += (log.y[k] - r.fitted[k]) * (log.y[k] - r.fitted[k]);
  const int N = static_cast<int>(log.size());
  r.fit_percent = fit_percent(log.y, r.fitted);
  r.residual_std = std::sqrt(r.sse / std::max(1, N - r.parameters));
  r.aic = information_criterion(Criterion::kAic, r.sse, N, r.parameters);
  r.bic = information_criterion(Criterion::kBic, r.sse, N, r.parameters);

  const int m = r.orders.num_order, n = r.orders.den_order;
  if (!fit.coefficient_covariance.empty()) {
    const int nc = physical_coefficient_count(fit.layout);
    const auto sd = [&](int i) {
      return std::sqrt(std::max(0.0, fit.coefficient_covariance[static_cast<size_t>(i * nc + i)]));
    };
    for (int i = 0; i <= m; ++i) r.num_stddev.push_back(sd(i));
    r.den_stddev.push_back(0.0);
    for (int i = 0; i < n; ++i) r.den_stddev.push_back(sd(m + 1 + i));
    r.offset_stddev = sd(m + 1 + n);
    int next = m + 2 + n;
    r.delay_stddev_s = fit.layout.free_delay ? sd(next++) * log.ts_s : 0.0;
    if (fit.layout.initial_state)
      for (int j = 0; j < n; ++j) r.initial_output_stddev.push_back(sd(next++));
  } else {
    r.covariance_message = fit.covariance_message.empty() ? "not computed" : fit.covariance_message;
  }

  r.dc_gain = r.model.dc_gain();
  r.poles = r.model.poles();
  r.zeros = r.model.zeros();
  const double T = log.duration_s();
  const std::string problem = stability_problem(r.poles, T);
  r.stable = r.model.is_stable() && problem.empty();
  const bool moved = fit.moved() || of.start_was_fit;
  // Not moving has two causes. The start can already be the optimum: on a noise-free log the
  // linear (ARX) start fits the data exactly, the residual is rounding (RMS below 1e-9 of the
  // output's span) and Levenberg-Marquardt has nothing left to do. Otherwise the cost is flat
  // there: the data do not excite the parameters (a zero gradient with a residual left).
  const double span = log_facts(log).output_span;
  const bool exact_fit =
      std::isfinite(r.sse) && span > 0.0 && std::sqrt(r.sse / std::max(1, N)) <= 1e-9 * span;

  if (!std::isfinite(fit.sse)) {
    r.status = FitStatus::kNotConverged;
    r.message = fit.ceres_message;
  } else if (!moved && !exact_fit) {
    r.status = FitStatus::kNotConverged;
    r.message =
        "the parameters did not move from their start (winning start: " + of.origin +
        "): the cost is flat there, so the data do not determine this model; try other orders "
        "or --delay";
  } else if (!r.stable) {
    r.status = FitStatus::kUnstable;
    r.message = problem;
  } else if (fit.converged) {
    r.status = FitStatus::kConverged;
    r.message = "converged";
  } else if (exact_fit) {
    r.status = FitStatus::kConverged;
    r.message = "converged: the model fits the log exactly (a noise-free log)";
  } else if (fit.iteration_limit) {
    r.status = FitStatus::kIterationLimit;
    r.message = "stopped at the iteration limit";
    r.warnings.push_back("Ceres stopped at the iteration limit (--max-iterations " +
                         std::to_string(ctx.max_iterations) +
                         ") before converging; the fit is usable but may still improve with more "
                         "iterations");
  } else {
    r.status = FitStatus::kNotConverged;
    r.message = "Ceres did not converge: " + fit.ceres_message;
  }

  if (!r.covariance_message.empty() && r.usable())
    r.warnings.push_back("no standard deviations: " + r.covariance_message);
  if (!r.num_stddev.empty()) {
    for (int i = 0; i <= m; ++i)
      // Not significantly different from zero (2 standard deviations).
      if (2.0 * r.num_stddev[static_cast<size_t>(i)] >
          std::abs(r.model.num[static_cast<size_t>(i)])) {
        r.warnings.push_back(
            "num[" + std::to_string(i) +
            "] = " + significant(r.model.num[static_cast<size_t>(i)], 4) +
            " is within 2 standard deviations (" +
            significant(r.num_stddev[static_cast<size_t>(i)], 3) +
            ") of zero: the data do not determine it (consider a lower numerator order)");
      }
  }
  for (const auto& z : r.zeros)
    for (const auto& p : r.poles)
      if (std::abs(z - p) < 0.02 * std::abs(p))
        r.warnings.push_back("near pole-zero cancellation at s = " + format_complex_list({p}, 4) +
                             ": consider lower orders");
  if (fit.layout.free_delay && ctx.max_delay_s && r.delay_s >= *ctx.max_delay_s - log.ts_s)
    r.warnings.push_back("the delay estimate sits at the search limit --max-delay");
  return r;
}

}  // namespace pdilc::ident
