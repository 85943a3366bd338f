#pragma once
// The shell scripts of the closed-loop check's sim/ folder (docs/export.md, "The closed-loop
// check", and docs/deploy.md, "In LinuxCNC's HAL"):
//  - run.sh [--reset] [--hal FILE] [--timeout S]: halcompiles pdilc_ff, pdilc_plant and the
//    table loader into sim/build once, installs the components into LinuxCNC's module directory
//    for the session (an earlier copy is put back), runs FILE (trial.hal) in one halrun and
//    always stops HAL; with trial.hal it checks that hal_record.txt has one line per period;
//  - trial.sh TABLE RECORD, inside a running session: loads TABLE with pdilc_ff_load (it waits
//    in the back buffer), fills the streamer, starts one trial (pdilc-plant.start), records its
//    N periods with halsampler, and checks that the trial played TABLE (tables-swapped + 1);
//  - learn.sh K CONFIG [--reset]: run.sh --hal learn.hal, whose learn_trials.sh runs K trials of
//    trial.sh in that one session with `pdilc export` (the next table file) and `pdilc learn`
//    between them: no halcompile and no restart between trials.
#include <string>
#include <vector>

#include "pdilc/export/export_files.hpp"
#include "pdilc/export/exported_controller.hpp"

namespace pdilc {

// `name` the export prefix, `samples` the trial's servo periods.
std::vector<ExportedFile> linuxcnc_sim_scripts(const ExportedController& c, const std::string& name,
                                               std::size_t samples);

}  // namespace pdilc
