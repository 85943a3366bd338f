#pragma once
// The trial a tuned config's tables belong to, run again by pdilc: the config's stage on the
// trajectory it was tuned on, feedback PID plus the learned feedforward exactly as the tuned
// run's last trial applied it (TDILC: sample k of the tables at sample k; PDILC: the master's
// table looked up at its reference position, the slave's at the master's measured position,
// inside the trial). No learning update: one trial. This is what the exported controller
// should do on the machine, and what the closed-loop check in LinuxCNC's HAL is compared with.
#include "pdilc/geometry/trajectory.hpp"
#include "pdilc/learning/trial.hpp"
#include "pdilc/tuning/tuned_config.hpp"

namespace pdilc {

// The config's trajectory at its stage's sample time (a built-in name or the CSV path it was
// tuned on); throws naming the file if the CSV cannot be read.
Trajectory tuned_config_trajectory(const TunedConfig& c);

// Throws, naming the field, unless the config's tables belong to `trajectory`: TDILC a table of
// its length; PDILC the master's travel (feedforward.master_start_um, master_end_um) and the
// rests (feedforward.rest_before, rest_after) as resolve_learning finds them on it.
void require_config_fits(const TunedConfig& c, const Trajectory& trajectory);

// The config's controller (feedback and learning gains, learning settings, tables) on the plants
// of `true_stage` (transfer functions, input delays, saturation, friction, sensor): the machine
// when it is not the model the config was tuned on. Throws unless both have the same sample
// time, naming both.
TunedConfig with_true_plants(const TunedConfig& c, const Stage& true_stage);

// Runs the trial on the exact (ZOH) path with an ideal sensor (the HAL plant has none), whatever
// integrator or measurement model the config names; throws unless the stage is linear. The
// trace holds every sample and the exact contour error.
TrialTrace run_tuned_trial(const TunedConfig& c, const Trajectory& trajectory);

}  // namespace pdilc
