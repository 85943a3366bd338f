#pragma once
// The outcome of an identification: a value, never an exception. Whether
// the fit converged and is usable is its status; the model is reported as
//   G(s) = (b_m s^m + ... + b_0) / (s^n + a_{n-1} s^{n-1} + ... + a_0) e^{-s tau}
// (den monic, descending powers), with the fit percent (NRMSE)
//   fit = 100 (1 - ||y - y^|| / ||y - mean(y)||),
// standard deviations from Ceres' covariance scaled by the residual variance, DC gain, poles,
// zeros and stability.
#include <complex>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pdilc/identification/model_parameterisation.hpp"
#include "pdilc/identification/order_selection.hpp"
#include "pdilc/plants/transfer_function.hpp"

namespace pdilc::ident {

enum class FitStatus {
  kConverged,       // Ceres converged to a stable model: usable
  kIterationLimit,  // stopped at --max-iterations with a stable model that moved: usable, warned
  kNotConverged,    // Ceres failed, or the parameters never left their start
  kUnstable,        // the fit drove a pole onto (or past) the stability boundary
};
const char* status_name(FitStatus s);

// One row of the `--orders auto` comparison.
struct OrderComparison {
  ModelOrders orders;
  int parameters = 0;
  double sse = 0.0;
  double fit_percent = 0.0;
  double criterion = 0.0;  // AIC or BIC, see FitReport::criterion
  FitStatus status = FitStatus::kNotConverged;
};

struct FitReport {
  FitStatus status = FitStatus::kNotConverged;
  std::string message;  // why, in one sentence

  // The log.
  std::string source;
  double ts_s = 0.0;
  std::size_t samples = 0;

  // The model.
  ModelOrders orders;
  DelayMode delay_mode = DelayMode::kNone;
  TransferFunction model;  // den monic, descending powers
  double delay_s = 0.0;    // [s], may be a fraction of a sample
  // When this model was refitted at a rounded whole-sample delay: the free estimate [s] and
  // its standard deviation (refit_with_whole_sample_delay).
  std::optional<double> delay_estimate_s, delay_estimate_stddev_s;
  double offset = 0.0;  // resting output [µm]
  int parameters = 0;   // fitted parameters (numerator, denominator, offset, delay, state)

  // The log's timing and start (properties of the log, not of the model).
  bool feedthrough = false;  // y(k) sampled after u(k) was applied
  bool initial_state_estimated = false;
  std::string initial_state_reason;  // why estimated or zero
  // The plant's free response at the first sample and its time derivatives y^(j)(0),
  // j = 0 .. n-1 [µm / s^j], with standard deviations (estimated initial state only).
  std::vector<double> initial_output, initial_output_stddev;

  // Quality.
  double fit_percent = 0.0;
  double sse = 0.0;           // sum of squared residuals [µm^2]
  double residual_std = 0.0;  // sqrt(SSE / (N - p)) [µm]
  double aic = 0.0, bic = 0.0;
  Criterion criterion = Criterion::kBic;

  // Standard deviations (empty / nullopt when the covariance is unavailable).
  std::vector<double> num_stddev;  // like model.num
  std::vector<double> den_stddev;  // like model.den (0 for the monic leading 1)
  std::optional<double> delay_stddev_s, offset_stddev;
  std::string covariance_message;

  // Properties of the model.
  double dc_gain = 0.0;
  std::vector<std::complex<double>> poles, zeros;
  bool stable = false;

  std::vector<OrderComparison> comparison;  // filled by --orders auto
  std::vector<std::string> warnings;
  std::vector<double> fitted;  // y^ on the log's samples [µm]

  int iterations = 0;        // Ceres iterations of the winning start
  int starts = 0;            // starts refined by Ceres
  std::string start_origin;  // where the winning start came from ("grid", "arx", "nested", ...)

  bool usable() const {
    return status == FitStatus::kConverged || status == FitStatus::kIterationLimit;
  }
  // Whole samples of delay for a stage file and whether rounding was needed.
  int delay_samples_rounded() const;
  bool delay_is_whole_samples() const;

  std::string summary() const;     // multi-line human report
  nlohmann::json to_json() const;  // finite numbers only
};

// An s-polynomial (descending coefficients) in readable form: "6.9e-05 s^2 - 0.1402 s + 5.291".
std::string polynomial_text(const std::vector<double>& descending);

// Frequency response of the identified model at f [Hz] (delay included).
std::complex<double> frequency_response(const TransferFunction& tf, double delay_s, double f_hz);

}  // namespace pdilc::ident
