#pragma once
// CSV files of an exported controller, with '#' comment lines (units, sample time, provenance)
// before a header line; numbers as the shortest decimal that reads back as the same double.
//  - feedforward: TDILC "sample,t_s,ff_x,ff_y" (row k applied at sample k, t = k Ts);
//    PDILC "entry,part,index,x_<unit>,ff_x,ff_y": the hybrid table row by row, part 0 = the
//    rest before (index = sample k), 1 = the nodes (index = node i, x = its position), 2 = the
//    rest after (index = samples since the arrival); a "# lookup: key=value ..." comment line
//    holds the grid kind, the layout and the arrival rule's numbers.
//  - gains: one row per joint (0 = x, 1 = y): "joint,kp,ki,kd,u_limit,learn_kp,learn_ki,
//    learn_kd,learn_a,learn_b,spectral_radius,norm2,freq_sup" (u_limit 0: none).
#include <string>
#include <vector>

#include "pdilc/export/exported_controller.hpp"

namespace pdilc {

std::vector<std::string> feedforward_csv_header(const ExportedController& c);
std::string feedforward_csv(const ExportedController& c);
std::vector<std::string> gains_csv_header();
std::string gains_csv(const ExportedController& c);

}  // namespace pdilc
