#pragma once
// Command-line options shared by the subcommands that run a scenario (simulate, analyze,
// reproduce, tune): which stage, which trajectory, which integrator, and the learning controller.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "pdilc/geometry/trajectory.hpp"
#include "pdilc/learning/learning_setup.hpp"
#include "pdilc/plants/stage.hpp"
#include "pdilc/sim/axis_simulator.hpp"

namespace pdilc::cli {

// --stage, --trajectory, --axis-x, --axis-y bound to these strings.
void add_scenario_options(CLI::App* app, std::string& stage, std::string& trajectory,
                          std::string& axis_x, std::string& axis_y);

struct ScenarioOptions {
  std::string stage = "paper";
  std::string trajectory = "triangle";
  std::string integrator = "exact";
  std::string axis_x, axis_y;  // identified axis files replacing a plant

  void add_to(CLI::App* app, bool with_integrator = true);
  Stage load_stage() const;  // --stage, then --axis-x/--axis-y replace the plants
  Trajectory load_trajectory(const Stage& stage) const;
  Integrator parsed_integrator() const { return parse_integrator(integrator); }
};

struct LearningOptions {
  std::string controller = "fb";
  int iterations = 200;
  std::string q = "none";
  int lead = 1;
  std::string architecture = "parallel";
  std::optional<double> dx_um;
  std::string master = "x";
  std::string ends = "time";          // PDILC: time | pinned
  std::string index = "commanded";    // PDILC: commanded | measured
  std::string learn_x, learn_y;       // "KP,KI,KD" overrides of the stage's learning gains
  std::string law = "pd";             // TDILC: pd | norm-optimal:W[,WY] | adjoint:GAMMA[,GY]
  std::string learn_contour;          // CCILC: "KP,KI,KD" contour learning gains
  std::string coupling = "circular";  // CCILC: linear | circular | vector

  void add_to(CLI::App* app, const std::string& default_controller = "fb",
              bool with_iterations = true);
  LearningSettings settings() const;
};

// Parses "KP,KI,KD" (three numbers); `option` names the flag in messages.
PidGains parse_gains(const std::string& text, const std::string& option);

}  // namespace pdilc::cli
