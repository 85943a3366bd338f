#include "pdilc/identification/fit_report.hpp"

#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pdilc/base/constants.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/text_format.hpp"

namespace pdilc::ident {
namespace {

std::string list(const std::vector<double>& v, int precision = 6) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + significant(v[i], precision);
  return s + "]";
}

std::string polynomial_text_impl(const std::vector<double>& c) {
  std::ostringstream os;
  os << std::setprecision(5);
  const int deg = static_cast<int>(c.size()) - 1;
  bool first = true;
  for (int i = 0; i <= deg; ++i) {
    const double v = c[static_cast<size_t>(i)];
    if (v == 0.0 && deg > 0) continue;
    const int p = deg - i;
    if (first) {
      if (v < 0) os << "-";
    } else {
      os << (v < 0 ? " - " : " + ");
    }
    const double a = std::abs(v);
    if (!(a == 1.0 && p > 0)) os << a << (p > 0 ? " " : "");
    if (p > 1) os << "s^" << p;
    if (p == 1) os << "s";
    first = false;
  }
  return os.str();
}

nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

nlohmann::json complex_list(const std::vector<std::complex<double>>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& c : v) a.push_back({finite_or_null(c.real()), finite_or_null(c.imag())});
  return a;
}

}  // namespace

std::string polynomial_text(const std::vector<double>& c) { return polynomial_text_impl(c); }

const char* status_name(FitStatus s) {
  switch (s) {
    case FitStatus::kConverged:
      return "converged";
    case FitStatus::kIterationLimit:
      return "iteration limit";
    case FitStatus::kNotConverged:
      return "not converged";
    case FitStatus::kUnstable:
      return "unstable";
  }
  return "?";
}

int FitReport::delay_samples_rounded() const {
  return static_cast<int>(std::lround(delay_s / ts_s));
}

bool FitReport::delay_is_whole_samples() const {
  return std::abs(delay_s / ts_s - std::round(delay_s / ts_s)) <= 1e-6;
}

std::complex<double> frequency_response(const TransferFunction& tf, double delay_s, double f_hz) {
  const double w = 2.0 * kPi * f_hz;
  return tf.eval({0.0, w}) * std::exp(std::complex<double>(0.0, -w * delay_s));
}

std::string FitReport::summary() const {
  std::ostringstream os;
  os << std::setprecision(6);
  os << "identified " << source << " (" << samples << " samples, Ts = " << ts_s << " s, "
     << significant(ts_s * static_cast<double>(samples), 4) << " s)\n";
  if (!comparison.empty()) {
    os << "orders compared by " << criterion_name(criterion) << " (lower is better):\n";
    os << "     m  n  params        fit %        " << criterion_name(criterion) << "   status\n";
    for (const auto& c : comparison) {
      const bool chosen = c.orders == orders && usable();
      os << (chosen ? "  -> " : "     ") << c.orders.num_order << "  " << c.orders.den_order << "  "
         << std::setw(6) << c.parameters << "  " << std::setw(11) << std::fixed
         << std::setprecision(4) << c.fit_percent << "  " << std::setw(11) << std::setprecision(1)
         << c.criterion << "   " << status_name(c.status) << "\n"
         << std::defaultfloat << std::setprecision(6);
    }
  }
  os << "model (m = " << orders.num_order << ", n = " << orders.den_order << "):\n";
  os << "  G(s) = (" << polynomial_text(model.num) << ") / (" << polynomial_text(model.den) << ")";
  if (delay_s != 0.0) os << " e^(-" << significant(delay_s, 6) << " s)";
  os << "\n";
  os << "  num    = " << list(model.num, 7);
  if (!num_stddev.empty()) os << "   stddev " << list(num_stddev, 3);
  os << "\n  den    = " << list(model.den, 7);
  if (!den_stddev.empty()) os << "   stddev " << list(den_stddev, 3);
  os << "\n  delay  = " << significant(delay_s, 6) << " s (" << significant(delay_s / ts_s, 5)
     << " samples, "
     << (delay_mode == DelayMode::kAuto    ? "estimated"
         : delay_mode == DelayMode::kFixed ? "given"
                                           : "none")
     << ")";
  if (delay_stddev_s) os << "   stddev " << significant(*delay_stddev_s, 3) << " s";
  os << "\n  offset = " << significant(offset, 7);
  if (offset_stddev) os << "   stddev " << significant(*offset_stddev, 3);
  os << "\n  timing = "
     << (feedthrough ? "feedthrough: y(k) sampled after u(k) is applied"
                     : "y(k) sampled just before u(k) is applied");
  os << "\n  initial state " << initial_state_reason;
  if (initial_state_estimated && !initial_output.empty()) {
    os << "\n  free response at the first sample y^(j)(0) [/s^j] = " << list(initial_output, 5);
    if (!initial_output_stddev.empty()) os << "   stddev " << list(initial_output_stddev, 3);
  }
  os << "\n  fit    = " << std::fixed << std::setprecision(3) << fit_percent << " %"
     << std::defaultfloat << std::setprecision(6) << "   residual std "
     << significant(residual_std, 4) << "   AIC " << std::fixed << std::setprecision(1) << aic
     << "   BIC " << bic << std::defaultfloat << std::setprecision(6) << "\n";
  os << "  DC gain " << significant(dc_gain, 6) << "   poles " << format_complex_list(poles, 5)
     << "   zeros " << (zeros.empty() ? std::string("none") : format_complex_list(zeros, 5))
     << "   " << (stable ? "stable" : "NOT stable") << "\n";
  if (!covariance_message.empty()) os << "  stddev: " << covariance_message << "\n";
  os << "status: " << status_name(status) << " (" << message << "; " << iterations
     << " Ceres iterations, best of " << starts << " start" << (starts == 1 ? "" : "s")
     << ", winning start: " << start_origin << ")\n";
  for (const auto& w : warnings) os << "warning: " << w << "\n";
  return os.str();
}

nlohmann::json FitReport::to_json() const {
  nlohmann::json j;
  j["status"] = status_name(status);
  j["usable"] = usable();
  j["message"] = message;
  j["source"] = source;
  j["ts_s"] = ts_s;
  j["samples"] = samples;
  j["orders"] = {{"num", orders.num_order}, {"den", orders.den_order}};
  j["num"] = model.num;
  j["den"] = model.den;
  j["delay_s"] = finite_or_null(delay_s);
  j["delay_mode"] = delay_mode == DelayMode::kAuto    ? "auto"
                    : delay_mode == DelayMode::kFixed ? "fixed"
                                                      : "none";
  j["offset"] = finite_or_null(offset);
  j["fit_percent"] = finite_or_null(fit_percent);
  j["residual_std"] = finite_or_null(residual_std);
  j["sse"] = finite_or_null(sse);
  j["parameters"] = parameters;
  j["aic"] = finite_or_null(aic);
  j["bic"] = finite_or_null(bic);
  nlohmann::json sd;
  if (!num_stddev.empty()) {
    sd["num"] = num_stddev;
    sd["den"] = den_stddev;
    sd["delay_s"] = delay_stddev_s ? nlohmann::json(*delay_stddev_s) : nlohmann::json();
    sd["offset"] = offset_stddev ? nlohmann::json(*offset_stddev) : nlohmann::json();
  } else {
    sd["num"] = nullptr;
    sd["den"] = nullptr;
    sd["delay_s"] = nullptr;
    sd["offset"] = nullptr;
    sd["unavailable"] = covariance_message;
  }
  if (initial_state_estimated && !initial_output_stddev.empty())
    sd["initial_output"] = initial_output_stddev;
  j["stddev"] = sd;
  j["feedthrough"] = feedthrough;
  j["initial_state"] = {{"estimated", initial_state_estimated},
                        {"reason", initial_state_reason},
                        {"free_response", initial_output}};
  j["dc_gain"] = finite_or_null(dc_gain);
  j["poles"] = complex_list(poles);
  j["zeros"] = complex_list(zeros);
  j["stable"] = stable;
  nlohmann::json cmp = nlohmann::json::array();
  for (const auto& c : comparison)
    cmp.push_back({{"num_order", c.orders.num_order},
                   {"den_order", c.orders.den_order},
                   {"parameters", c.parameters},
                   {"fit_percent", finite_or_null(c.fit_percent)},
                   {"sse", finite_or_null(c.sse)},
                   {criterion_name(criterion), finite_or_null(c.criterion)},
                   {"status", status_name(c.status)}});
  j["comparison"] = cmp;
  if (!comparison.empty()) j["criterion"] = criterion_name(criterion);
  j["warnings"] = warnings;
  j["iterations"] = iterations;
  j["starts"] = starts;
  return j;
}

}  // namespace pdilc::ident
