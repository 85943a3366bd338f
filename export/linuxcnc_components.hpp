#pragma once
// The two halcompile components of a LinuxCNC export (docs/export.md, "The HAL components"):
//  - pdilc_ff.comp, the learned feedforward with its tables as data (a controller must not
//    read files in its servo thread, and a learning machine must take a new table without a
//    restart): two buffers per axis in HAL shared memory (hal_malloc), the servo function
//    plays the active one, copies the loader's blocks (pins load-*, linuxcnc_loader.hpp) into
//    the other, and makes a complete one active only in the first period of a trial (enable
//    rising): never during a trial. Pins: enable (bit in), out-x, out-y (float out [table
//    unit]), period-ok (bit out), sample (u32 out), entries, layout, active-buffer,
//    tables-swapped (u32 out), table-pending (bit out); PDILC: master-cmd (float in [unit]),
//    master-pos (float in [unit], index measured only), master-offset (float in [unit], the
//    work offset, read at each trial's start: the lookup uses position - master-offset),
//    left-start, arrived (bit out). The lookup is the C header's, which is pdilc's own: PDILC
//    a trial from the period in which enable rises, its hybrid table [rest before | nodes |
//    rest after] with the rests timed by the commanded master (the arrival rule), the master's
//    nodes at its commanded position, the slave's at the commanded (index commanded) or
//    measured (index measured) master position; TDILC an internal counter started by enable,
//    table[clamp(k, 0, N-1)]. Outputs 0 while enable is FALSE or the thread period is not the
//    tuned one, and zeros until a table is loaded.
//  - pdilc_plant.comp (sim/), the stage as pdilc simulates it on the exact path: per axis the
//    ZOH matrices of AxisLoop::from_axis, with the output row scaled to machine units, the input
//    delay, and pdilc's loop semantics split over two functions: `read` (first in the thread,
//    as a driver's read) writes y(k) = C x_k + D u_p(k-1), sampled before the new input;
//    `write` (last, as a driver's write) applies this period's input: x_{k+1} = Ad x_k + Bd u_p(k).
//    It also sequences the check's trials: a rising `start` begins one, `running` and the
//    enables are TRUE for `periods` periods, and between trials the stage rests at 0.
#include <string>

#include "pdilc/export/exported_controller.hpp"
#include "pdilc/plants/stage.hpp"

namespace pdilc {

// `name` is the export prefix (it prefixes the C symbols inside the component).
std::string linuxcnc_ff_comp(const ExportedController& c, const std::string& name);
// Throws naming the axis unless the stage is linear (the exact path: no u_limit, no friction).
std::string linuxcnc_plant_comp(const ExportedController& c, const Stage& stage);

}  // namespace pdilc
