#include "pdilc/tuning/tune_scenario.hpp"

#include <limits>
#include <sstream>

#include "pdilc/analysis/noise_response.hpp"
#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/integer_text.hpp"
#include "pdilc/base/size_limits.hpp"
#include "pdilc/io/toml_fields.hpp"
#include "pdilc/plants/stage_file.hpp"

namespace pdilc {
namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream is(s);
  std::string part;
  while (std::getline(is, part, ',')) out.push_back(part);
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& p : v) s += (s.empty() ? "" : ",") + p;
  return s;
}

std::vector<Architecture> parse_architectures(const std::string& list) {
  std::vector<Architecture> out;
  for (const auto& a : split(list)) out.push_back(parse_architecture(a));
  return out;
}

std::vector<int> parse_leads(const std::string& list, const std::string& what) {
  std::vector<int> out;
  for (const auto& m : split(list))
    out.push_back(static_cast<int>(parse_integer(m, 1, kMaxTrialSamples, what + " " + list)));
  return out;
}

// Standard deviations of an identified axis file ([identified].stddev_num / stddev_den).
// The identified residual standard deviation of an axis file [µm] (0: none or no file): what
// the log's measurement noise is at most (the model's own error is in it too).
double read_residual_std(const std::string& file) {
  if (file.empty()) return 0.0;
  const TomlValue doc = parse_toml_file(file);
  const TomlTable root(doc, "");
  if (auto id = root.optional_table("identified"))
    if (id->has("residual_std")) return std::max(0.0, id->number("residual_std"));
  return 0.0;
}

void read_stddev(const std::string& file, std::vector<double>& num, std::vector<double>& den) {
  if (file.empty()) return;
  const TomlValue doc = parse_toml_file(file);
  const TomlTable root(doc, "");
  if (auto id = root.optional_table("identified")) {
    if (id->has("stddev_num")) num = id->numbers("stddev_num");
    if (id->has("stddev_den")) den = id->numbers("stddev_den");
  }
}

}  // namespace

TuneSettings TuneScenario::resolved_settings() const {
  TuneSettings s = settings;
  s.controller = parse_controller(controller);
  s.objective = TuneObjective::parse(objective, LearningSettings::kMaxIterations);
  if (s.objective.kind != ObjectiveKind::converged) s.iterations = s.objective.iterations;
  s.architectures = parse_architectures(architectures);
  s.leads = parse_leads(leads, "--leads");
  s.ends = parse_pdilc_ends(ends);
  s.index = parse_pdilc_index(index);
  s.requirement = parse_requirement(require);
  s.local = parse_local_method(local);
  s.validate();
  return s;
}

void apply_tune_scenario(const std::string& text, const std::string& name, TuneScenario& sc,
                         const std::function<bool(const std::string& key)>& keep) {
  const TomlValue doc = parse_toml_text(text, name);
  const TomlTable root(doc, "");
  root.allow_only({"tune"});
  const TomlTable t = root.table("tune");
  t.allow_only({"stage",         "trajectory",    "axis_x",
                "axis_y",        "controller",    "objective",
                "iterations",    "long_run",      "free",
                "fix",           "architectures", "leads",
                "q_order",       "weight_axes",   "weight_speed",
                "ms_max",        "rho_margin",    "monotonic_margin",
                "u_max",         "u_auto_factor", "u_margin",
                "seed",          "global_points", "local_starts",
                "max_evals",     "max_time_s",    "threads",
                "robust",        "robust_plants", "out",
                "ends",          "index",         "require",
                "max_transient", "expand_box",    "global_radius",
                "local",         "robust_stages", "monotonic_band_hz"});
  const auto take = [&](const char* key) { return t.has(key) && !(keep && keep(key)); };
  // A value of the file must be valid whether or not the command line overrides it: each is
  // checked on default settings that differ from the defaults in that value only, so that an
  // error of TuneSettings::validate() is that key's and is reported on its line.
  const auto check = [&](const char* key, const std::function<void(TuneSettings&)>& set) {
    TuneSettings probe;
    set(probe);
    try {
      probe.validate();
    } catch (const Error& e) {
      t.fail_at(key, e.what());
    }
    if (take(key)) set(sc.settings);
  };
  const auto text_key = [&](const char* key, std::string& field) {
    if (!t.has(key)) return;
    const std::string v = t.string_or(key, "");
    if (take(key)) field = v;
  };
  const auto number = [&](const char* key, double TuneSettings::*field) {
    if (!t.has(key)) return;
    const double v = t.number(key);
    check(key, [&](TuneSettings& s) { s.*field = v; });
  };
  const auto integer = [&](const char* key, auto TuneSettings::*field, long long lo, long long hi) {
    if (!t.has(key)) return;
    using Int = std::decay_t<decltype(std::declval<TuneSettings&>().*field)>;
    const Int v = t.integer<Int>(key, lo, hi);
    check(key, [&](TuneSettings& s) { s.*field = v; });
  };
  // A list as an array of strings or one comma-separated string.
  const auto list = [&](const char* key) {
    return t.value().at(key).is_array() ? join(t.strings(key)) : t.string_or(key, "");
  };
  const auto at_key = [&](const char* key, const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      t.fail_at(key, e.what());
    }
  };

  text_key("stage", sc.stage);
  text_key("trajectory", sc.trajectory);
  text_key("axis_x", sc.axis_x);
  text_key("axis_y", sc.axis_y);
  text_key("out", sc.out);
  if (t.has("robust_stages")) {
    const std::string v = list("robust_stages");
    if (take("robust_stages")) sc.robust_stages = v;
  }
  if (t.has("controller")) {
    const std::string c = t.string_or("controller", "");
    at_key("controller", [&] {
      TuneSettings probe;
      probe.controller = parse_controller(c);
      probe.validate();
    });
    if (take("controller")) sc.controller = c;
  }
  if (t.has("ends")) {
    const std::string v = t.string_or("ends", "");
    at_key("ends", [&] { (void)parse_pdilc_ends(v); });
    if (take("ends")) sc.ends = v;
  }
  if (t.has("index")) {
    const std::string v = t.string_or("index", "");
    at_key("index", [&] { (void)parse_pdilc_index(v); });
    if (take("index")) sc.index = v;
  }
  if (t.has("objective")) {
    const std::string v = t.string_or("objective", "");
    at_key("objective", [&] { (void)TuneObjective::parse(v, LearningSettings::kMaxIterations); });
    if (take("objective")) sc.objective = v;
  }
  if (t.has("architectures")) {
    const std::string v = list("architectures");
    at_key("architectures", [&] {
      TuneSettings probe;
      probe.architectures = parse_architectures(v);
      probe.validate();
    });
    if (take("architectures")) sc.architectures = v;
  }
  if (t.has("leads")) {
    std::string v;
    if (t.value().at("leads").is_array()) {
      for (long long m : t.integers("leads", 1, kMaxTrialSamples))
        v += (v.empty() ? "" : ",") + std::to_string(m);
    } else {
      v = t.string_or("leads", "");
    }
    at_key("leads", [&] {
      TuneSettings probe;
      probe.leads = parse_leads(v, "lead");
      probe.validate();
    });
    if (take("leads")) sc.leads = v;
  }
  for (const char* key : {"free", "fix"}) {
    if (!t.has(key)) continue;
    const auto v = t.strings(key);
    // The parameter names and the syntax, checked on the defaults of the built-in stage.
    ParameterSpace probe =
        ParameterSpace::defaults(builtin_paper_stage(), ControllerKind::pdilc, 1.0);
    for (std::size_t i = 0; i < v.size(); ++i)
      at_key(key, [&] { probe.apply(v[i], std::string(key) + "[" + std::to_string(i) + "]"); });
    if (take(key)) (std::string(key) == "free" ? sc.free : sc.fix) = v;
  }
  using S = TuneSettings;
  const long long int_max = std::numeric_limits<int>::max();
  integer("iterations", &S::iterations, 1, LearningSettings::kMaxIterations);
  integer("long_run", &S::long_run_iterations, -1, LearningSettings::kMaxIterations);
  integer("q_order", &S::q_order, 1, int_max);
  number("weight_axes", &S::weight_axes);
  number("weight_speed", &S::weight_speed);
  number("ms_max", &S::ms_max);
  number("rho_margin", &S::rho_margin);
  number("monotonic_margin", &S::monotonic_margin);
  number("monotonic_band_hz", &S::monotonic_band_hz);
  number("max_transient", &S::max_transient);
  number("global_radius", &S::global_radius);
  if (t.has("require")) {
    const std::string v = t.string_or("require", "monotonic");
    at_key("require", [&] { parse_requirement(v); });
    if (take("require")) sc.require = v;
  }
  if (t.has("local")) {
    const std::string v = t.string_or("local", sc.local);
    at_key("local", [&] { parse_local_method(v); });
    if (take("local")) sc.local = v;
  }
  if (t.has("expand_box")) {
    const bool v = t.boolean_or("expand_box", true);
    if (take("expand_box")) sc.settings.expand_box = v;
  }
  if (t.has("u_max")) {
    const std::string v = t.value().at("u_max").is_string()
                              ? t.string_or("u_max", "auto")
                              : toml_float(t.number("u_max"), "u_max");
    check("u_max", [&](TuneSettings& s) { s.u_max = v; });
  }
  number("u_auto_factor", &S::u_auto_factor);
  number("u_margin", &S::u_margin);
  integer("seed", &S::seed, 0, std::numeric_limits<unsigned>::max());
  integer("global_points", &S::global_points, 1, int_max);
  integer("local_starts", &S::local_starts, 0, int_max);
  integer("max_evals", &S::max_evals, 1, std::numeric_limits<long>::max());
  number("max_time_s", &S::max_time_s);
  integer("threads", &S::threads, 1, int_max);
  integer("robust_plants", &S::robust_plants, 1, int_max);
  if (t.has("robust")) {
    const bool v = t.boolean_or("robust", false);
    if (take("robust")) sc.settings.robust = v;
  }
}

void apply_tune_scenario_file(const std::string& path, TuneScenario& scenario,
                              const std::function<bool(const std::string& key)>& keep) {
  apply_tune_scenario(read_file(path, kMaxTomlBytes), path, scenario, keep);
}

TuneScenario load_tune_scenario(const std::string& path) {
  TuneScenario s;
  apply_tune_scenario_file(path, s);
  return s;
}

TuneRequest make_tune_request(const TuneScenario& sc, const Stage& stage) {
  return make_tune_request(sc, stage, make_trajectory(sc.trajectory, stage.ts_s));
}

TuneRequest make_tune_request(const TuneScenario& sc, const Stage& stage,
                              const Trajectory& trajectory) {
  TuneRequest req;
  req.stage = stage;
  req.trajectory = trajectory;
  req.settings = sc.resolved_settings();
  // The learning grid's step sets the scale of the learning kd bounds.
  LearningSettings probe;
  probe.controller = req.settings.controller;
  const double step = resolve_learning(req.stage, req.trajectory, probe).step;
  req.space = ParameterSpace::defaults(req.stage, req.settings.controller, step);
  // The identified noise of axis files enters the converged objective where the stage itself
  // has no measurement model for that axis (the simulations stay as the stage says).
  const std::string* files[2] = {&sc.axis_x, &sc.axis_y};
  for (int a = 0; a < 2; ++a)
    if (!(effective_noise_um(req.stage.axis(a).measurement) > 0.0))
      req.settings.objective_noise_um[a] = read_residual_std(*files[a]);
  for (const auto& a : sc.free) req.space.apply(a, "--free");
  for (const auto& a : sc.fix) req.space.apply(a, "--fix");
  req.space.check_free_parameters();
  for (const std::string& file : split(sc.robust_stages)) {
    require(!file.empty(), "--robust-stages '", sc.robust_stages,
            "': expected stage files separated by commas, got an empty name");
    Stage s;
    try {
      s = load_stage_file(file);
    } catch (const Error& e) {
      fail("--robust-stages: ", e.what());
    }
    require(s.ts_s == stage.ts_s, "--robust-stages: ", file, ": ts_s = ", s.ts_s,
            " s, the tuned stage's is ", stage.ts_s,
            " s: expected the same sample time for every stage (one trajectory, one controller)");
    req.stages.push_back(s);
  }
  if (req.settings.robust) {
    std::vector<double> num[2], den[2];
    read_stddev(sc.axis_x, num[0], den[0]);
    read_stddev(sc.axis_y, num[1], den[1]);
    require(!num[0].empty() || !num[1].empty(),
            "--robust needs identified axes with standard deviations: pass "
            "--axis-x/--axis-y files written by `pdilc identify --out`");
    req.perturbed = perturbed_stages(req.stage, num, den, req.settings.robust_plants,
                                     req.settings.robust_sigma, req.settings.seed);
  }
  return req;
}

}  // namespace pdilc
