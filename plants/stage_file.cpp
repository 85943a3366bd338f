#include "pdilc/plants/stage_file.hpp"

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <utility>

#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/base/size_limits.hpp"

namespace pdilc {
namespace {

PidGains pid_from(const TomlTable& t) {
  t.allow_only({"kp", "ki", "kd"});
  PidGains g;
  g.kp = t.number_or("kp", 0.0);
  g.ki = t.number_or("ki", 0.0);
  g.kd = t.number_or("kd", 0.0);
  for (const auto& [key, v] : {std::pair{"kp", g.kp}, {"ki", g.ki}, {"kd", g.kd}})
    if (!(std::abs(v) <= kMaxPidGain))
      t.fail_at(key, exact_number(v, key) + ": expected a gain within +-" +
                         exact_number(kMaxPidGain, "limit"));
  return g;
}

std::string fmt(double v) {
  std::ostringstream os;
  os << std::setprecision(17) << v;
  std::string s = os.str();
  // TOML needs a float to look like one.
  if (s.find_first_of(".eE") == std::string::npos && s.find("inf") == std::string::npos &&
      s.find("nan") == std::string::npos)
    s += ".0";
  return s;
}

}  // namespace

AxisModel axis_from_toml(const TomlTable& t, double ts_s) {
  t.allow_only({"num", "den", "delay_samples", "delay_s", "u_limit", "feedback", "learning",
                "friction", "measurement", "offset", "identified"});
  AxisModel a;
  a.plant.num = t.numbers("num");
  a.plant.den = t.numbers("den");
  try {
    a.plant.validate(t.path());
  } catch (const Error& e) {
    // Each problem on the line of the coefficients it is about.
    std::string what = e.what();
    if (t.path().empty() && !what.empty() && what.front() == '.') what.erase(0, 1);
    const bool den = what.rfind(t.field("den"), 0) == 0;
    fail(toml_where(t.value().at(den ? "den" : "num")), ": ", what);
  }
  if (t.has("delay_samples") && t.has("delay_s"))
    t.fail_at("delay_s", "give delay_samples or delay_s, not both");
  const auto d =
      t.integer_or<long long>("delay_samples", 0, std::numeric_limits<long long>::max(), 0);
  if (d > kMaxDelaySamples) t.fail_at("delay_samples", delay_size_message(static_cast<double>(d)));
  a.delay_samples = static_cast<int>(d);
  if (t.has("delay_s")) {
    const double ds = t.number("delay_s");
    const double samples = ds / ts_s;
    if (ds < 0.0 || std::abs(samples - std::round(samples)) > 1e-6)
      t.fail_at("delay_s", "expected a whole number of samples >= 0 (ts_s = " + fmt(ts_s) +
                               "), got " + fmt(ds) + " s");
    if (samples > static_cast<double>(kMaxDelaySamples))
      t.fail_at("delay_s", fmt(ds) + " s at ts_s = " + fmt(ts_s) +
                               " s: " + delay_size_message(std::round(samples)));
    a.delay_samples = static_cast<int>(std::lround(samples));
  }
  if (t.has("u_limit")) {
    const double ul = t.number("u_limit");
    if (!(ul > 0.0)) t.fail_at("u_limit", "expected > 0 [input units]");
    a.u_limit = ul;
  }
  if (auto f = t.optional_table("feedback")) a.feedback = pid_from(*f);
  if (auto f = t.optional_table("learning")) a.learning = pid_from(*f);
  if (auto f = t.optional_table("friction")) {
    f->allow_only({"coulomb", "viscous", "smoothing_velocity"});
    a.friction.coulomb = f->number_or("coulomb", 0.0);
    a.friction.viscous = f->number_or("viscous", 0.0);
    a.friction.smoothing_velocity = f->number_or("smoothing_velocity", 1.0);
    if (a.friction.coulomb < 0.0) f->fail_at("coulomb", "expected >= 0 [input units]");
    if (a.friction.viscous < 0.0) f->fail_at("viscous", "expected >= 0");
    if (!(a.friction.smoothing_velocity > 0.0))
      f->fail_at("smoothing_velocity", "expected > 0 [µm/s]");
  }
  if (auto m = t.optional_table("measurement")) {
    m->allow_only({"noise_um", "quantization_um", "seed"});
    a.measurement.noise_um = m->number_or("noise_um", 0.0);
    a.measurement.quantization_um = m->number_or("quantization_um", 0.0);
    a.measurement.seed =
        m->integer_or<std::uint64_t>("seed", 0, std::numeric_limits<long long>::max(), 1);
    if (a.measurement.noise_um < 0.0) m->fail_at("noise_um", "expected >= 0 [µm]");
    if (a.measurement.quantization_um < 0.0) m->fail_at("quantization_um", "expected >= 0 [µm]");
  }
  // `offset` and `identified` are informational entries written by `pdilc identify`.
  if (t.has("offset")) (void)t.number("offset");
  if (auto id = t.optional_table("identified")) (void)id;
  return a;
}

Stage stage_from_table(const TomlTable& root) {
  root.allow_only({"name", "description", "ts_s", "x", "y"});
  Stage s;
  s.name = root.string_or("name", "stage");
  s.description = root.string_or("description", "");
  s.ts_s = root.number("ts_s");
  if (!(s.ts_s > 0.0)) root.fail_at("ts_s", "expected a sample period > 0 [s], got " + fmt(s.ts_s));
  s.x = axis_from_toml(root.table("x"), s.ts_s);
  s.y = axis_from_toml(root.table("y"), s.ts_s);
  try {
    s.validate();
  } catch (const Error& e) {
    fail(toml_where(root.value()), ": ", e.what());
  }
  return s;
}

Stage stage_from_toml(const TomlValue& doc) { return stage_from_table(TomlTable(doc, "")); }

Stage parse_stage_toml(const std::string& text, const std::string& name) {
  return stage_from_toml(parse_toml_text(text, name));
}

Stage load_stage_file(const std::string& path) { return stage_from_toml(parse_toml_file(path)); }

const Stage& builtin_paper_stage() {
  static const Stage stage =
      parse_stage_toml(builtin_paper_stage_toml(), "plants/paper_stage.toml");
  return stage;
}

Stage load_stage(const std::string& path_or_builtin) {
  if (path_or_builtin.empty() || path_or_builtin == "paper") return builtin_paper_stage();
  return load_stage_file(path_or_builtin);
}

void write_axis(TomlWriter& w, const AxisModel& a, const std::string& name) {
  const std::string prefix = name.empty() ? "" : name + ".";
  if (!name.empty()) w.table(name);
  w.numbers("num", a.plant.num)
      .numbers("den", a.plant.den)
      .integer("delay_samples", a.delay_samples);
  if (a.u_limit) w.number("u_limit", *a.u_limit);
  for (const auto& [table, g] : {std::pair{"feedback", a.feedback}, {"learning", a.learning}})
    w.table(prefix + table).number("kp", g.kp).number("ki", g.ki).number("kd", g.kd);
  w.table(prefix + "friction")
      .number("coulomb", a.friction.coulomb)
      .number("viscous", a.friction.viscous)
      .number("smoothing_velocity", a.friction.smoothing_velocity);
  if (a.measurement.active())
    w.table(prefix + "measurement")
        .number("noise_um", a.measurement.noise_um)
        .number("quantization_um", a.measurement.quantization_um)
        .integer("seed", static_cast<long long>(a.measurement.seed));
}

void write_stage(TomlWriter& w, const Stage& s, const std::string& table) {
  const std::string prefix = table.empty() ? "" : table + ".";
  if (table.empty())
    w.comment("pdilc stage file (units: position [µm], time [s], plant input [input units])");
  else
    w.table(table);
  w.text("name", s.name).text("description", s.description).number("ts_s", s.ts_s);
  write_axis(w, s.x, prefix + "x");
  write_axis(w, s.y, prefix + "y");
}

std::string axis_to_toml(const AxisModel& a, const std::string& name) {
  TomlWriter w("axis " + name);
  write_axis(w, a, name);
  return w.str();
}

std::string stage_to_toml(const Stage& s, const std::string& table) {
  TomlWriter w("stage file");
  write_stage(w, s, table);
  return w.str();
}

}  // namespace pdilc
