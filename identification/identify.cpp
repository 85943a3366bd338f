#include "pdilc/identification/identify.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

#include "pdilc/base/error.hpp"
#include "pdilc/base/parallel_for.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/identification/delay_search.hpp"
#include "pdilc/identification/fit_assessment.hpp"
#include "pdilc/identification/order_fit.hpp"

namespace pdilc::ident {
namespace {

int parameter_count(const ModelOrders& o, const OrderFitSettings& s) {
  return o.num_order + 1 + o.den_order + 1 + (s.delay_mode == DelayMode::kAuto ? 1 : 0) +
         (s.initial_state ? o.den_order : 0);
}

// Throws unless the log has enough response for the parameters of these orders.
void require_enough_data(const IoLog& log, const IdentifyOptions& opt, const ModelOrders& o,
                         const OrderFitSettings& s) {
  const int p = parameter_count(o, s);
  const int response = static_cast<int>(log.size() - log_facts(log).first_input_change);
  require(response >= opt.min_samples_per_parameter * p, log.name, ": orders m = ", o.num_order,
          ", n = ", o.den_order, " need ", p, " parameters, but the log has ", response,
          " samples of response (from the first input change): expected at least ",
          opt.min_samples_per_parameter, " per parameter (orders too high for the data)");
}

struct Done {
  OrderFit fit;
  FitReport report;
};

// Starts that extend the fits of the orders nested below `o`: (m-1, n) with the same poles
// (contained: the extra numerator coefficient starts at its best value), (m-1, n-1) with an
// extra pole (contained: a zero cancels it), and (m, n-1) with an extra pole far above the
// log's bandwidth (10/Ts: a lag of a tenth of a sample).
std::vector<StartCandidate> nested_starts(const std::map<ModelOrders, Done>& done,
                                          const ModelOrders& o, double ts_s) {
  std::vector<StartCandidate> out;
  const auto add = [&](ModelOrders lower, std::optional<double> extra_pole) {
    const auto it = done.find(lower);
    if (it == done.end() || !std::isfinite(it->second.fit.fit.sse)) return;
    const FitReport& r = it->second.report;
    StartCandidate c;
    c.poles = r.poles;
    if (extra_pole) c.poles.push_back(*extra_pole);
    for (auto& p : c.poles)
      if (p.real() >= 0.0) p = {-std::max(1e-6, std::abs(p.real())), p.imag()};
    c.delay_samples = r.delay_s / ts_s;
    c.origin = "nested " + std::to_string(lower.num_order) + "/" + std::to_string(lower.den_order);
    c.guard = true;
    out.push_back(c);
  };
  const int m = o.num_order, n = o.den_order;
  if (m >= 1) add({m - 1, n}, std::nullopt);
  if (m >= 1 && n >= 2) {
    const auto it = done.find({m - 1, n - 1});
    if (it != done.end()) add({m - 1, n - 1}, -3.0 * pole_scale(it->second.report.poles));
  }
  if (n >= 2 && m <= n - 1) add({m, n - 1}, -10.0 / ts_s);
  return out;
}

}  // namespace

InitialStateMode parse_initial_state(const std::string& text) {
  if (text == "auto") return InitialStateMode::kAuto;
  if (text == "zero") return InitialStateMode::kZero;
  if (text == "estimate") return InitialStateMode::kEstimate;
  fail("--initial-state \"", text, "\": expected zero, estimate or auto");
}

InitialStateChoice judge_initial_state(const IoLog& log, InitialStateMode mode) {
  if (mode == InitialStateMode::kZero)
    return {false, "zero (--initial-state zero: at rest, with zero input, before the log)"};
  if (mode == InitialStateMode::kEstimate) return {true, "estimated (--initial-state estimate)"};
  const LogFacts f = log_facts(log);
  const std::size_t k0 = f.first_input_change;
  if (k0 == 0)
    return {true, "estimated: the input is already " + significant(log.u[0]) +
                      " at the first sample, so the log does not show the plant at rest"};
  if (k0 < 5)
    return {true, "estimated: only " + std::to_string(k0) +
                      " samples before the first input change, too few to show the plant at rest"};
  // At rest: the output stays within 5 noise standard deviations of its median before the input
  // first changes.
  std::vector<double> before(log.y.begin(), log.y.begin() + static_cast<long>(k0));
  std::nth_element(before.begin(), before.begin() + static_cast<long>(k0 / 2), before.end());
  const double med = before[k0 / 2];
  double dev = 0.0;
  for (std::size_t k = 0; k < k0; ++k) dev = std::max(dev, std::abs(log.y[k] - med));
  const double tol = 5.0 * f.noise_std + 1e-12 * std::max(1.0, std::abs(med));
  if (dev > tol)
    return {true, "estimated: the output moves by up to " + significant(dev, 4) + " in the " +
                      std::to_string(k0) + " samples before the first input change (noise std " +
                      significant(f.noise_std, 3) + "), so the log does not start at rest"};
  return {false, "zero: the output rests within " + significant(dev, 3) +
                     " (5 noise std: " + significant(tol, 3) + ") over the " + std::to_string(k0) +
                     " samples before the first input change"};
}

void IdentifyOptions::validate() const {
  if (orders) {
    require(orders->den_order >= 1 && orders->den_order <= kMaxDenOrder,
            "--den-order = ", orders->den_order, ": expected 1..", kMaxDenOrder);
    require(orders->num_order >= 0 && orders->num_order <= orders->den_order,
            "--num-order = ", orders->num_order, ": expected 0..", orders->den_order,
            " (at most the denominator order: proper model)");
  }
  require(max_den_order >= 1 && max_den_order <= kMaxDenOrder, "--max-order = ", max_den_order,
          ": expected 1..", kMaxDenOrder);
  require(starts >= 1 && starts <= 50, "--starts = ", starts, ": expected 1..50");
  if (delay_mode == DelayMode::kFixed)
    require(std::isfinite(delay_s) && delay_s >= 0.0, "--delay = ", delay_s,
            ": expected none, auto or seconds >= 0");
  if (max_delay_s)
    require(std::isfinite(*max_delay_s) && *max_delay_s >= 0.0, "--max-delay = ", *max_delay_s,
            ": expected seconds >= 0");
  require(ceres.max_iterations >= 1, "--max-iterations = ", ceres.max_iterations,
          ": expected >= 1");
  require(min_samples_per_parameter >= 1, "min_samples_per_parameter must be >= 1");
  require(threads >= 0 && threads <= 256, "--threads = ", threads, ": expected 0..256");
}

FitReport identify(const IoLog& log, const IdentifyOptions& opt) {
  opt.validate();
  validate_io_log(log);
  const int N = static_cast<int>(log.size());
  const InitialStateChoice init = judge_initial_state(log, opt.initial_state);
  OrderFitSettings s;
  s.delay_mode = opt.delay_mode;
  s.initial_state = init.estimate;
  s.feedthrough = opt.feedthrough;
  s.starts = opt.starts;
  s.grid = opt.start_strategy == StartStrategy::kScreened;
  s.ceres = opt.ceres;
  if (opt.delay_mode == DelayMode::kAuto) {
    s.max_delay_samples = delay_upper_bound_samples(log, opt.max_delay_s);
  } else if (opt.delay_mode == DelayMode::kFixed) {
    s.fixed_delay_samples = opt.delay_s / log.ts_s;
    require(s.fixed_delay_samples < N / 2.0, log.name, ": --delay ", opt.delay_s,
            " s is more than half the log");
  }
  AssessmentContext ctx;
  ctx.delay_mode = opt.delay_mode;
  ctx.criterion = opt.criterion;
  ctx.max_delay_s = opt.max_delay_s;
  ctx.max_iterations = opt.ceres.max_iterations;
  ctx.initial_state_estimated = init.estimate;
  ctx.initial_state_reason = init.reason;

  // The orders to fit: every candidate (auto), or the requested one and those nested below it.
  std::vector<ModelOrders> lattice;
  std::string skipped;
  for (const auto& o : candidate_orders(opt.orders ? opt.orders->den_order : opt.max_den_order)) {
    if (opt.orders && o.num_order > opt.orders->num_order) continue;
    if (!opt.orders && !lattice.empty()) {
      try {  // orders the data cannot support end the search; lower ones still run
        require_enough_data(log, opt, o, s);
      } catch (const Error& e) {
        if (skipped.empty()) skipped = e.what();
        continue;
      }
    }
    lattice.push_back(o);
  }
  if (opt.orders) require_enough_data(log, opt, *opt.orders, s);

  // Wavefronts of m + n: each order needs only those of smaller m + n; the fits of one front
  // run side by side.
  const int threads = opt.threads > 0
                          ? opt.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::map<ModelOrders, Done> done;
  for (int level = 1; level <= 2 * kMaxDenOrder; ++level) {
    std::vector<ModelOrders> front;
    for (const auto& o : lattice)
      if (o.num_order + o.den_order == level) front.push_back(o);
    std::vector<std::vector<StartCandidate>> guards;
    for (const auto& o : front) guards.push_back(nested_starts(done, o, log.ts_s));
    std::vector<Done> results(front.size());
    std::vector<std::exception_ptr> errors(front.size());
    parallel_for(front.size(), threads, [&](std::size_t k) {
      try {  // nothing may escape a worker thread: recorded and rethrown after the join
        results[k].fit = fit_order(log, front[k], s, guards[k]);
        results[k].report = assess_fit(log, ctx, results[k].fit);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    });
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
    for (size_t k = 0; k < front.size(); ++k) done[front[k]] = std::move(results[k]);
  }

  if (opt.orders) return done.at(*opt.orders).report;
  // --orders auto: ranked by the criterion among the usable fits.
  std::vector<OrderComparison> table;
  const FitReport* best = nullptr;
  for (const auto& o : lattice) {
    const FitReport& r = done.at(o).report;
    const double ic = opt.criterion == Criterion::kBic ? r.bic : r.aic;
    table.push_back({o, r.parameters, r.sse, r.fit_percent, ic, r.status});
    const double best_ic = best ? (opt.criterion == Criterion::kBic ? best->bic : best->aic)
                                : std::numeric_limits<double>::infinity();
    if (r.usable() && (!best || !best->usable() || ic < best_ic)) best = &r;
    if (!best) best = &r;  // keep something to report if nothing is usable
  }
  FitReport out = *best;
  out.comparison = table;
  out.criterion = opt.criterion;
  if (!skipped.empty()) out.warnings.push_back("order search stopped: " + skipped);
  return out;
}

FitReport refit_with_whole_sample_delay(const IoLog& log, const FitReport& report,
                                        const IdentifyOptions& options) {
  IdentifyOptions o = options;
  o.orders = report.orders;
  o.delay_mode = DelayMode::kFixed;
  o.delay_s = report.delay_samples_rounded() * log.ts_s;
  o.initial_state =
      report.initial_state_estimated ? InitialStateMode::kEstimate : InitialStateMode::kZero;
  FitReport r = identify(log, o);
  r.delay_mode = report.delay_mode;
  r.comparison = report.comparison;
  r.initial_state_reason = report.initial_state_reason;
  r.delay_estimate_s = report.delay_s;
  r.delay_estimate_stddev_s = report.delay_stddev_s;
  r.warnings.insert(r.warnings.begin(),
                    "delay estimate " + significant(report.delay_s) + " s (" +
                        significant(report.delay_s / log.ts_s, 5) + " samples) rounded to " +
                        std::to_string(report.delay_samples_rounded()) +
                        " whole samples for the stage file and the model refitted (fit " +
                        significant(r.fit_percent, 6) + " % against " +
                        significant(report.fit_percent, 6) + " %)");
  return r;
}

}  // namespace pdilc::ident
