#include "pdilc/identification/axis_file.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <utility>

#include "pdilc/base/error.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/io/toml_fields.hpp"
#include "pdilc/io/toml_writer.hpp"
#include "pdilc/plants/stage_file.hpp"

namespace pdilc::ident {

std::string identified_axis_toml(const FitReport& r, const AxisModel* gains) {
  require(r.usable(), r.source, ": the fit is ", status_name(r.status), " (", r.message,
          "): no axis file written");
  require(r.delay_is_whole_samples(), r.source, ": the delay ", r.delay_s,
          " s is not a whole number of samples (Ts = ", r.ts_s,
          " s): refit with the rounded delay before writing an axis file");
  std::ostringstream head;
  head << "pdilc stage axis identified by `pdilc identify` from " << r.source << "\n";
  head << "G(s) = (" << polynomial_text(r.model.num) << ") / (" << polynomial_text(r.model.den)
       << ")";
  if (r.delay_s != 0.0) head << " e^(-" << significant(r.delay_s) << " s)";
  head << "\nfit " << significant(r.fit_percent, 6) << " % over " << r.samples
       << " samples at Ts = " << r.ts_s << " s\n"
       << "Use it as an axis of a stage (pdilc simulate); the numbers under [identified] are "
          "informational.";
  TomlWriter w("identified axis file");
  w.comment(head.str());
  w.numbers("num", r.model.num).numbers("den", r.model.den);
  w.integer("delay_samples", r.delay_samples_rounded())
      .note("whole samples at Ts = " + significant(r.ts_s) + " s");
  w.number("offset", r.offset).note("resting output in the log [µm] (informational)");
  if (gains) {
    for (const auto& [table, g] :
         {std::pair{"feedback", gains->feedback}, std::pair{"learning", gains->learning}})
      w.table(table).number("kp", g.kp).number("ki", g.ki).number("kd", g.kd);
  }
  w.table("identified")
      .text("tool", "pdilc identify")
      .text("source", r.source)
      .number("ts_s", r.ts_s)
      .integer("samples", static_cast<long long>(r.samples))
      .integer("num_order", r.orders.num_order)
      .integer("den_order", r.orders.den_order)
      .number("fit_percent", r.fit_percent)
      .number("residual_std", r.residual_std)
      .number("delay_s_estimate", r.delay_estimate_s.value_or(r.delay_s));
  if (r.delay_estimate_stddev_s) w.number("stddev_delay_s_estimate", *r.delay_estimate_stddev_s);
  w.boolean("delay_rounded", r.delay_estimate_s.has_value()).number("dc_gain", r.dc_gain);
  // Properties of the log (how it was sampled, how it started), not of the model.
  w.boolean("feedthrough", r.feedthrough)
      .note("true: the log's y(k) was sampled after u(k) was applied")
      .boolean("initial_state_estimated", r.initial_state_estimated);
  if (r.initial_state_estimated && !r.initial_output.empty())
    w.numbers("log_initial_free_response", r.initial_output)
        .note("y^(j)(0) [/s^j] of the log's plant at its first sample");
  if (!r.num_stddev.empty()) {
    w.numbers("stddev_num", r.num_stddev).numbers("stddev_den", r.den_stddev);
    if (r.delay_stddev_s) w.number("stddev_delay_s", *r.delay_stddev_s);
    if (r.offset_stddev) w.number("stddev_offset", *r.offset_stddev);
  }
  for (const auto& warning : r.warnings) w.comment("warning: " + warning);
  return w.str();
}

AxisModel load_identified_axis(const std::string& path) {
  const TomlValue doc = parse_toml_file(path);
  const TomlTable root(doc, "");
  const auto id = root.optional_table("identified");
  if (!id) root.fail_at("identified", "missing: not an axis file written by `pdilc identify`");
  id->allow_only({"tool", "source", "ts_s", "samples", "num_order", "den_order", "fit_percent",
                  "residual_std", "delay_s_estimate", "stddev_delay_s_estimate", "delay_rounded",
                  "dc_gain", "stddev_num", "stddev_den", "stddev_delay_s", "stddev_offset",
                  "feedthrough", "initial_state_estimated", "log_initial_free_response"});
  const double ts = id->number("ts_s");
  if (!(ts > 0.0)) id->fail_at("ts_s", "expected a sample period > 0 [s]");
  AxisModel axis = axis_from_toml(root, ts);
  try {
    axis.validate(path);
  } catch (const Error& e) {
    fail(toml_where(doc), ": ", e.what());
  }
  require(axis.plant.is_stable(), path, ": the plant is not stable (poles ",
          format_complex_list(axis.plant.poles()), ")");
  // The informational entries must agree with the model they describe.
  const long m = id->integer_or("num_order", static_cast<long>(axis.plant.num.size()) - 1);
  const long n = id->integer_or("den_order", static_cast<long>(axis.plant.den.size()) - 1);
  if (m != static_cast<long>(axis.plant.num.size()) - 1)
    id->fail_at("num_order", "= " + std::to_string(m) + ": num has " +
                                 std::to_string(axis.plant.num.size()) + " coefficients");
  if (n != static_cast<long>(axis.plant.den.size()) - 1)
    id->fail_at("den_order", "= " + std::to_string(n) + ": den has " +
                                 std::to_string(axis.plant.den.size()) + " coefficients");
  if (id->has("fit_percent")) {
    const double f = id->number("fit_percent");
    if (!(f <= 100.0)) id->fail_at("fit_percent", "expected a fit percent <= 100");
  }
  if (id->has("samples") && id->integer_or("samples", 0) < 1)
    id->fail_at("samples", "expected an integer >= 1");
  for (const char* key : {"stddev_num", "stddev_den"})
    if (id->has(key))
      for (double v : id->numbers(key))
        if (!(v >= 0.0)) id->fail_at(key, "expected standard deviations >= 0");
  if (id->has("stddev_num") && id->numbers("stddev_num").size() != axis.plant.num.size())
    id->fail_at("stddev_num", "expected one entry per num coefficient");
  if (id->has("stddev_den") && id->numbers("stddev_den").size() != axis.plant.den.size())
    id->fail_at("stddev_den", "expected one entry per den coefficient");
  return axis;
}

}  // namespace pdilc::ident
