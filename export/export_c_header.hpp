#pragma once
// A plain C99 header of an exported controller (compiles with gcc -std=c99 -Wall -Wextra
// -Werror and with g++): include guard, units in comments, the gains as macros, the learned
// tables as static const double arrays, and per axis one lookup function:
//   PDILC (position-indexed): double NAME_ff_x_at(double p), p = master position [unit], the
//     table value of the cell that holds p, with exactly the simulator's rule
//     (PositionGrid::cell): floor((p*UM_PER_UNIT - X0_UM)/DX_UM + 1e-9) clamped to the grid;
//   TDILC (time-indexed): double NAME_ff_x_at_sample(long k), table[clamp(k, 0, N-1)].
// No allocation and no state: safe to call from a real-time thread.
#include <string>

#include "pdilc/export/exported_controller.hpp"

namespace pdilc {

// `name` must be a C identifier: it prefixes every symbol (functions and arrays in lower case as
// given, macros in upper case).
std::string c_header(const ExportedController& c, const std::string& name);
// The part of the header that holds the learned tables and their lookup functions (the table-size
// and grid macros, the arrays, NAME_ff_cell / NAME_ff_index and the _at functions), for code that
// embeds the tables itself. It uses NAME_UM_PER_UNIT (PDILC) and floor(); the embedding code
// defines the one and includes what declares the other. With `tables_as_data` the tables are not
// in it (no arrays, no _at functions): the code passes its own to NAME_ff_value (PDILC) or indexes
// them with NAME_ff_index (TDILC), as the HAL component pdilc_ff.comp does with the tables it
// loads at run time.
std::string c_feedforward_block(const ExportedController& c, const std::string& name,
                                bool tables_as_data = false);

}  // namespace pdilc
