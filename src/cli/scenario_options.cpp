#include "scenario_options.hpp"

#include <cmath>
#include <sstream>

#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/identification/axis_file.hpp"
#include "pdilc/io/delimited_text.hpp"
#include "pdilc/io/toml_fields.hpp"
#include "pdilc/plants/stage_file.hpp"

namespace pdilc::cli {

void add_scenario_options(CLI::App* app, std::string& stage, std::string& trajectory,
                          std::string& axis_x, std::string& axis_y) {
  app->add_option("--stage", stage,
                  "stage file (TOML), or 'paper' for the built-in stage of eq. (25)")
      ->capture_default_str();
  app->add_option("--trajectory", trajectory,
                  "triangle | parabola | FILE.csv (header t,x,y; s, µm, µm)")
      ->capture_default_str();
  app->add_option("--axis-x", axis_x,
                  "axis file (e.g. from `pdilc identify --out`) replacing x's plant");
  app->add_option("--axis-y", axis_y, "axis file replacing y's plant");
}

void ScenarioOptions::add_to(CLI::App* app, bool with_integrator) {
  add_scenario_options(app, stage, trajectory, axis_x, axis_y);
  if (with_integrator)
    app->add_option("--integrator", integrator,
                    "exact (ZOH, linear plants) | cvode (SUNDIALS, any plant)")
        ->capture_default_str();
}

Stage ScenarioOptions::load_stage() const {
  Stage s = pdilc::load_stage(stage);
  // An axis file replaces the plant (and delay) and keeps the stage's gains. A file written by
  // `pdilc identify` is checked as such, including its sample period.
  const auto replace = [&](AxisModel& axis, const std::string& file, const char* option) {
    if (file.empty()) return;
    const TomlValue doc = parse_toml_file(file);
    const TomlTable root(doc, "");
    AxisModel a;
    if (root.has("identified")) {
      a = ident::load_identified_axis(file);
      const double ts = root.table("identified").number("ts_s");
      require(std::abs(ts - s.ts_s) <= 1e-9 * s.ts_s, option, " ", file,
              ": identified at ts_s = ", ts, " s but the stage samples at ", s.ts_s, " s");
    } else {
      a = axis_from_toml(root, s.ts_s);
    }
    axis.plant = a.plant;
    axis.delay_samples = a.delay_samples;
  };
  replace(s.x, axis_x, "--axis-x");
  replace(s.y, axis_y, "--axis-y");
  s.validate();
  return s;
}

Trajectory ScenarioOptions::load_trajectory(const Stage& s) const {
  return make_trajectory(trajectory, s.ts_s);
}

PidGains parse_gains(const std::string& text, const std::string& option) {
  std::istringstream is(text);
  std::string part;
  std::vector<double> v;
  while (std::getline(is, part, ',')) {
    const auto x = finite_number_from_text(trim_blanks(part));
    if (!x) fail(option, " ", text, ": \"", part, "\" is not a number (expected KP,KI,KD)");
    v.push_back(*x);
  }
  require(v.size() == 3, option, " ", text, ": expected three numbers KP,KI,KD");
  return {v[0], v[1], v[2]};
}

void LearningOptions::add_to(CLI::App* app, const std::string& default_controller,
                             bool with_iterations) {
  controller = default_controller;
  app->add_option("--controller", controller,
                  "fb | tdilc | pdilc | ccilc (cross-coupled: TDILC plus learning on the estimated "
                  "contour error)")
      ->capture_default_str();
  if (with_iterations)
    app->add_option("--iterations", iterations,
                    "learning iterations after iteration 0 (feedback only)")
        ->capture_default_str();
  app->add_option("--q", q,
                  "Q filter: none | forget:F | lowpass:ORDER:HZ[:F] (F: its DC gain; PDILC: Hz at "
                  "the nominal master speed)")
      ->capture_default_str();
  app->add_option("--lead", lead, "lead m: learn from e(k+m)")->capture_default_str();
  app->add_option(
         "--architecture", architecture,
         "parallel (learned signal added to the PID output) | serial (added to the reference)")
      ->capture_default_str();
  app->add_option(
      "--dx", dx_um,
      "PDILC position sampling distance Δx [µm] (default: the master's largest travel per sample)");
  app->add_option("--master", master, "PDILC master axis: x | y")->capture_default_str();
  app->add_option("--ends", ends,
                  "PDILC's rests at the ends: time (learned in time, a hybrid table) | pinned "
                  "(position table only, end nodes pinned to zero: the paper-literal table)")
      ->capture_default_str();
  app->add_option("--index", index,
                  "PDILC's slave lookup: commanded (at the commanded master position, one node "
                  "per reference sample) | measured (at the measured master position on the "
                  "uniform dx grid: the paper's reading)")
      ->capture_default_str();
  app->add_option("--learn-x", learn_x,
                  "x learning gains KP,KI,KD (default: the stage's [x.learning])");
  app->add_option("--learn-y", learn_y,
                  "y learning gains KP,KI,KD (default: the stage's [y.learning])");
  app->add_option("--law", law,
                  "TDILC learning law: pd (eq. (20)) | norm-optimal:W (argmin ||e||^2 + "
                  "W ||du||^2 on the loop model, W > 0; W or WX,WY) | adjoint:GAMMA (gradient, "
                  "du = GAMMA P^T e, 0 < GAMMA < 2/||P||^2; GAMMA or GX,GY); the model-based laws "
                  "need --lead 1")
      ->capture_default_str();
  app->add_option("--learn-contour", learn_contour,
                  "CCILC contour learning gains KP,KI,KD (default: the mean of the axes' "
                  "learning gains)");
  app->add_option("--coupling", coupling,
                  "CCILC coupling gains: linear (Koren, eq. (11)) | circular (Koren and Lo, "
                  "eq. (12)) | vector (the normal of eq. (14))")
      ->capture_default_str();
}

LearningSettings LearningOptions::settings() const {
  LearningSettings s;
  s.controller = parse_controller(controller);
  s.iterations = iterations;
  s.q = QFilterSpec::parse(q);
  s.lead = lead;
  s.architecture = parse_architecture(architecture);
  s.dx_um = dx_um;
  require(master == "x" || master == "y", "--master ", master, ": expected x or y");
  s.master = master == "x" ? 0 : 1;
  s.ends = parse_pdilc_ends(ends);
  s.index = parse_pdilc_index(index);
  if (!learn_x.empty()) s.gains_x = parse_gains(learn_x, "--learn-x");
  if (!learn_y.empty()) s.gains_y = parse_gains(learn_y, "--learn-y");
  s.law = LawSpec::parse(law);
  if (!learn_contour.empty()) s.gains_contour = parse_gains(learn_contour, "--learn-contour");
  s.coupling = parse_contour_estimator(coupling, "--coupling");
  s.validate();
  return s;
}

}  // namespace pdilc::cli
