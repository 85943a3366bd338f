#pragma once
// The position unit an exported controller works in. pdilc works in µm and seconds; LinuxCNC
// works in machine units (mm or inch, [TRAJ] LINEAR_UNITS) per second. Time stays in seconds and
// the controller output in the stage model's input units (e.g. volts at the amplifier), so only
// lengths are rescaled: a gain per µm becomes a gain per machine unit by multiplying with
// um_per_unit (Pgain [out/mm] = Kp [out/µm] * 1000 µm/mm).
#include <string>

namespace pdilc {

enum class MachineUnits { mm, um, inch };

// "mm" | "um" | "inch"; throws naming --machine-units otherwise.
MachineUnits parse_machine_units(const std::string& name);
const char* to_string(MachineUnits u);  // "mm", "um", "inch" (ASCII: written into every file)
// Micrometres per machine unit: 1000 (mm), 1 (um), 25400 (inch, exactly).
double um_per_unit(MachineUnits u);

}  // namespace pdilc
