#pragma once
// A `pdilc tune` scenario: what to tune on (stage, trajectory, identified axis files), what to
// tune and how (controller, enumerated architectures and leads, free and fixed parameters, the
// search's settings), and where the report goes. The command line and the [tune] table of a
// scenario file (docs/tuning.md, examples/tune_scenario.toml) fill the same struct; every key of
// the file mirrors the option of the same name.
#include <functional>
#include <string>
#include <vector>

#include "pdilc/tuning/tune.hpp"

namespace pdilc {

struct TuneScenario {
  std::string stage = "paper";          // "paper" or a stage file
  std::string trajectory = "triangle";  // triangle | parabola | FILE.csv
  std::string axis_x, axis_y;           // identified axis files replacing a plant (optional)
  std::string controller = "pdilc";     // tdilc | pdilc
  std::string objective = "converged";  // converged | at:J | mean:J (TuneObjective)
  std::string architectures = "parallel,serial";        // enumerated, comma-separated
  std::string leads = "1,2,3,5,8,12,20,30,50";          // leads m, comma-separated
  std::string ends = "time";                            // PDILC: time | pinned
  std::string index = "commanded";                      // PDILC: commanded | measured
  std::string require = "monotonic";                    // monotonic | rho
  std::string local = to_string(TuneSettings{}.local);  // slsqp | cobyla
  std::vector<std::string> free, fix;                   // "NAME=LO:HI[:log]", "NAME=VALUE"
  std::string robust_stages;  // more stage files in the worst case, comma-separated (optional)
  TuneSettings settings;      // controller, architectures, leads: see above
  std::string out = "report/tune";  // report directory

  // The settings with the controller, objective (at:J and mean:J set the iterations J),
  // architectures and leads parsed; throws naming the option.
  TuneSettings resolved_settings() const;
};

// Reads the [tune] table of a scenario document into `scenario`, except the keys for which
// `keep(key)` is true (the command line gave them, and wins). Every key present is checked,
// kept or not: a bad value throws pdilc::Error "FILE:LINE: tune.KEY: ...".
void apply_tune_scenario(const std::string& text, const std::string& name, TuneScenario& scenario,
                         const std::function<bool(const std::string& key)>& keep = {});
void apply_tune_scenario_file(const std::string& path, TuneScenario& scenario,
                              const std::function<bool(const std::string& key)>& keep = {});
// Defaults, then the file.
TuneScenario load_tune_scenario(const std::string& path);

// The request of a scenario on `stage`: the scenario's stage with its axis files applied (the
// caller loads it; identified axis files are the identification layer's). The trajectory, the
// resolved settings, the parameter space with `free` and `fix` applied, and for a robust search
// the perturbed plants drawn within the axis files' standard deviations.
TuneRequest make_tune_request(const TuneScenario& scenario, const Stage& stage);
// The same on a trajectory already made (the scenario's `trajectory` is not read).
TuneRequest make_tune_request(const TuneScenario& scenario, const Stage& stage,
                              const Trajectory& trajectory);

}  // namespace pdilc
