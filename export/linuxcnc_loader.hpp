#pragma once
// pdilc_ff_load.c, the userspace loader of pdilc_ff's tables (docs/export.md, "Tables as data"):
//   loadusr -w pdilc_ff_load INSTANCE FILE
// reads and checks the whole table file (linuxcnc_table.hpp) before it touches HAL, refusing a
// bad one with one line (file, line, entry, what was expected) and exit status 1; then, as HAL
// component INSTANCE-load, links its pins to the instance's load pins (signals INSTANCE-load-*)
// and sends the table: begin, blocks of linuxcnc::kLoadBlock entries per axis, commit, one
// command per servo period, each acknowledged by the component's servo function (load-ack =
// load-seq). It exits when the table waits complete in the back buffer (table-pending TRUE),
// to be played from the next trial start. Without an answer for 5 s (the servo thread does not
// run) it gives up, and the active table stays.
#include <string>

#include "pdilc/export/exported_controller.hpp"

namespace pdilc {

// The C source, after the export's provenance comment (the code is the same for every export).
// Build: halcompile --compile --userspace pdilc_ff_load.c.
std::string linuxcnc_loader_source(const ExportedController& c);

}  // namespace pdilc
