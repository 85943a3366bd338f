#pragma once
// The table file of pdilc_ff (PREFIX.table, docs/export.md, "Tables as data"): the learned
// feedforward of both axes as the userspace loader pdilc_ff_load reads it and hands it to the
// component between trials. Text, so that a user can read it and a truncated copy is detected:
//   # comment lines (provenance)
//   pdilc-ff-table 1
//   layout 0xHHHHHHHH      the component's table layout (linuxcnc_table_layout)
//   entries N              entries per axis
//   x y                    N lines, entry i of each axis [table unit], shortest exact decimals
//   end
// The layout ties a table to the component it was exported with: the same number of entries is
// not enough (a PDILC table of another grid or other rests would be played at the wrong places).
#include <cstdint>
#include <string>

#include "pdilc/export/exported_controller.hpp"

namespace pdilc {

// FNV-1a (32 bit) of everything the component's lookup compiles in: the controller kind, the
// entry count, PDILC's rests, grid nodes, index and arrival rule. Equal for the configs that
// `pdilc learn` makes from one another (it changes only the tables).
std::uint32_t linuxcnc_table_layout(const ExportedController& c);
std::string linuxcnc_table_file(const ExportedController& c);

}  // namespace pdilc
