// `pdilc identify LOG.csv`: fit an axis transfer function to a "t,u,y" log
// (docs/identification.md).
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.hpp"
#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/identification/axis_file.hpp"
#include "pdilc/identification/fit_plot.hpp"
#include "pdilc/identification/identify.hpp"
#include "pdilc/plants/stage_file.hpp"

namespace pdilc::cli {
namespace {

struct IdentifyArgs {
  std::string log_path;
  std::optional<int> num_order, den_order;
  std::string orders;  // "" or "auto"
  int max_order = 4;
  std::string criterion = "bic";
  std::string delay = "none";  // none | auto | seconds
  std::optional<double> max_delay_s;
  std::optional<double> ts_s;
  std::string initial_state = "auto";  // auto | zero | estimate
  bool feedthrough = false;
  std::string columns;  // "" or T,U,Y
  int starts = 3;
  int max_iterations = 100;
  int threads = 0;
  std::string out, plot, gains_from, axis = "x";
  bool json = false;
};

ident::IdentifyOptions options_from(const IdentifyArgs& a) {
  ident::IdentifyOptions o;
  const bool explicit_orders = a.num_order || a.den_order;
  if (!a.orders.empty() && a.orders != "auto") fail("--orders \"", a.orders, "\": expected auto");
  if (a.orders == "auto" && explicit_orders)
    fail("--orders auto and --num-order/--den-order: give one or the other");
  if (explicit_orders) {
    if (!a.den_order)
      fail("--num-order ", *a.num_order, " without --den-order: give both (or --orders auto)");
    // --den-order alone: strictly proper, m = n - 1.
    o.orders = ident::ModelOrders{a.num_order ? *a.num_order : *a.den_order - 1, *a.den_order};
  }
  o.max_den_order = a.max_order;
  o.criterion = ident::parse_criterion(a.criterion);
  if (a.delay == "none") {
    o.delay_mode = ident::DelayMode::kNone;
  } else if (a.delay == "auto") {
    o.delay_mode = ident::DelayMode::kAuto;
  } else {
    const auto delay = finite_number_from_text(a.delay);
    const double v = delay ? *delay : -1.0;
    if (v < 0.0) fail("--delay \"", a.delay, "\": expected none, auto or a delay in seconds >= 0");
    o.delay_mode = v == 0.0 ? ident::DelayMode::kNone : ident::DelayMode::kFixed;
    o.delay_s = v;
  }
  o.max_delay_s = a.max_delay_s;
  o.initial_state = ident::parse_initial_state(a.initial_state);
  o.feedthrough = a.feedthrough;
  o.threads = a.threads;
  o.starts = a.starts;
  o.ceres.max_iterations = a.max_iterations;
  o.validate();
  return o;
}

int run_identify(const IdentifyArgs& a) {
  const ident::IdentifyOptions opt = options_from(a);
  if (a.axis != "x" && a.axis != "y") fail("--axis \"", a.axis, "\": expected x or y");
  std::optional<Stage> gains_stage;
  if (!a.gains_from.empty()) gains_stage = load_stage(a.gains_from);
  const ident::LogColumns columns =
      a.columns.empty() ? ident::LogColumns{} : ident::parse_log_columns(a.columns);
  const ident::IoLog log = ident::read_io_log(a.log_path, a.ts_s, columns);
  const ident::FitReport report = ident::identify(log, opt);

  nlohmann::json out_info;
  std::string note;
  bool wrote = false;
  if (!a.out.empty() && report.usable()) {
    ident::FitReport to_write = report;
    if (!report.delay_is_whole_samples())
      to_write = ident::refit_with_whole_sample_delay(log, report, opt);
    if (to_write.usable()) {
      const AxisModel* gains = gains_stage ? &gains_stage->axis(a.axis == "x" ? 0 : 1) : nullptr;
      write_file_atomic(a.out, ident::identified_axis_toml(to_write, gains));
      (void)ident::load_identified_axis(a.out);  // the file loads and validates as a stage axis
      wrote = true;
      out_info = {{"path", a.out},
                  {"delay_samples", to_write.delay_samples_rounded()},
                  {"num", to_write.model.num},
                  {"den", to_write.model.den},
                  {"fit_percent", to_write.fit_percent},
                  {"refitted", !report.delay_is_whole_samples()}};
      note = "axis file: wrote " + a.out +
             " (delay_samples = " + std::to_string(to_write.delay_samples_rounded()) + ")";
      if (!report.delay_is_whole_samples()) note += "\n  " + to_write.warnings.front();
    } else {
      note = "axis file: not written: the refit at a whole-sample delay is " +
             std::string(ident::status_name(to_write.status)) + " (" + to_write.message + ")";
    }
  }
  if (!a.plot.empty()) ident::plot_fit(log, report, a.plot);

  if (a.json) {
    nlohmann::json j = report.to_json();
    if (!a.out.empty()) j["axis_file"] = wrote ? out_info : nlohmann::json();
    if (!a.plot.empty()) j["plot"] = a.plot;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << report.summary();
    if (!note.empty()) std::cout << note << "\n";
    if (!a.plot.empty()) std::cout << "plot: wrote " << a.plot << "\n";
  }
  if (!report.usable()) {
    std::cerr << "pdilc: identify: the fit is " << ident::status_name(report.status) << ": "
              << report.message << (a.out.empty() ? "" : "; no axis file written") << "\n";
    return 1;
  }
  if (!a.out.empty() && !wrote) {
    std::cerr << "pdilc: identify: " << note << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

void add_identify_command(CLI::App& app) {
  auto args = std::make_shared<IdentifyArgs>();
  CLI::App* sub = app.add_subcommand("identify",
                                     "Fit G(s) = (b_m s^m + ... + b_0)/(s^n + ... + a_0) e^{-s "
                                     "tau} (+ offset) to a t,u,y log by output-error "
                                     "least squares (Ceres)");
  sub->add_option("log", args->log_path,
                  "log with a header naming t, u, y (',' ';' or tab separated, uniform sampling)")
      ->required();
  sub->add_option("--columns", args->columns,
                  "T,U,Y: the time, input and output columns by header name or 1-based index");
  sub->add_option("--initial-state", args->initial_state,
                  "zero (at rest before the log), estimate (fitted with the model) or auto "
                  "(estimate unless the log starts at rest)")
      ->capture_default_str();
  sub->add_flag("--feedthrough", args->feedthrough,
                "the log's y(k) was sampled after u(k) was applied (u(k) acts on y(k))");
  sub->add_option("--threads", args->threads, "fits run side by side (0: one per core)")
      ->capture_default_str();
  sub->add_option("--num-order", args->num_order, "numerator order m (0..n)");
  sub->add_option("--den-order", args->den_order, "denominator order n (1..6); alone: m = n - 1");
  sub->add_option("--orders", args->orders,
                  "auto: try 0 <= m <= n <= --max-order and pick by --criterion (default when no "
                  "orders are given)");
  sub->add_option("--max-order", args->max_order, "largest n tried by --orders auto")
      ->capture_default_str();
  sub->add_option("--criterion", args->criterion, "bic or aic, for --orders auto")
      ->capture_default_str();
  sub->add_option("--delay", args->delay, "input delay: none, auto (searched) or seconds")
      ->capture_default_str();
  sub->add_option("--max-delay", args->max_delay_s, "largest delay searched by --delay auto [s]");
  sub->add_option("--ts", args->ts_s, "expected sample period [s]: the log must match it");
  sub->add_option("--starts", args->starts, "distinct starts refined by Ceres")
      ->capture_default_str();
  sub->add_option("--max-iterations", args->max_iterations, "Ceres iteration limit per start")
      ->capture_default_str();
  sub->add_option("--out", args->out,
                  "write the model as a stage-axis TOML file (simulate loads it)");
  sub->add_option("--gains-from", args->gains_from,
                  "copy feedback/learning gains into --out from this stage (paper or FILE)");
  sub->add_option("--axis", args->axis, "which axis of --gains-from (x or y)")
      ->capture_default_str();
  sub->add_flag("--json", args->json, "print the report as JSON");
  sub->add_option("--plot", args->plot,
                  "plot measured against fitted output (FILE.png or FILE.svg, gnuplot)");
  on_run(sub, [args] { return run_identify(*args); });
}

}  // namespace pdilc::cli
