#pragma once
// The closed-loop check's files in the export's sim/ folder (docs/export.md, "The closed-loop
// check"): one trial of the tuned controller in LinuxCNC's servo thread, with the simulated stage
// in place of the machine.
//  - reference.stream: the trajectory's reference r_x r_y [unit], one line per servo period
//    (halstreamer's format), played by LinuxCNC's streamer as the motion controller would;
//  - session.hal: servo-thread at Ts, pdilc_plant.read (which also sequences the trials), the
//    streamer and a command gate per axis (0 between trials), the exported NAME.hal as it is
//    (pdilc_ff, pid, sum2 in its order), pdilc_plant.write, and sampler recording positions and
//    plant inputs in every period of a trial (times 2^100, exactly, so that halsampler's %f
//    loses nothing); then `start`: the session rests until a trial starts;
//  - trial.hal: the session and one trial (trial.sh) of the exported table NAME.table;
//  - learn.hal: the session and K learning trials (learn_trials.sh);
//  - the scripts run.sh, trial.sh, learn_trials.sh, learn.sh (linuxcnc_sim_scripts.hpp).
#include <string>

#include "pdilc/export/export_files.hpp"
#include "pdilc/export/exported_controller.hpp"
#include "pdilc/geometry/trajectory.hpp"

namespace pdilc {

// The files, named "sim/...". `trajectory` is the one the config was tuned on (its reference is
// the trial's command; for a time-indexed table, as long as the table); `name` the export
// prefix.
std::vector<ExportedFile> linuxcnc_sim_files(const ExportedController& c, const Stage& stage,
                                             const Trajectory& trajectory, const std::string& name);

}  // namespace pdilc
