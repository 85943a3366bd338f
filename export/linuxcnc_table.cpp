#include "pdilc/export/linuxcnc_table.hpp"

#include <cstdio>
#include <sstream>

#include "pdilc/base/number_text.hpp"
#include "pdilc/export/export_header_text.hpp"
#include "pdilc/export/linuxcnc_names.hpp"

namespace pdilc {

std::uint32_t linuxcnc_table_layout(const ExportedController& c) {
  std::ostringstream os;
  os << to_string(c.controller) << " " << c.table_size;
  if (c.position_indexed()) {
    os << " " << c.rest_before << " " << c.rest_after << " " << c.grid_um.nodes << " "
       << (c.sample_grid() ? "samples" : "uniform") << " " << exact_number(c.grid_um.x0, "x0")
       << " " << exact_number(c.grid_um.dx, "dx") << " " << to_string(c.index) << " " << c.master
       << " " << exact_number(c.master_start_um, "master start") << " "
       << exact_number(c.master_end_um, "master end") << " "
       << exact_number(c.rest_tol_um, "rest tolerance") << " "
       << exact_number(c.um_per_unit, "um_per_unit");
    if (c.sample_grid())
      for (double p : c.grid_um.positions) os << " " << exact_number(p, "grid node");
  }
  std::uint32_t h = 2166136261u;  // FNV-1a offset basis and prime (32 bit)
  for (unsigned char ch : os.str()) h = (h ^ ch) * 16777619u;
  return h;
}

std::string linuxcnc_table_file(const ExportedController& c) {
  std::vector<std::string> head = export_preamble(c, "table file of pdilc_ff");
  head.push_back("");
  head.push_back("Load it with `loadusr -w " + std::string(linuxcnc::kLoader) +
                 " NAME-ff FILE` while the servo thread runs:");
  head.push_back("the component plays it from the next trial start. Entry i of x and y [" +
                 c.feedforward_unit() + "] per line.");
  char layout[16];
  std::snprintf(layout, sizeof layout, "0x%08x", static_cast<unsigned>(linuxcnc_table_layout(c)));
  std::ostringstream os;
  os << comment_block(head, "# ") << linuxcnc::kTableMagic << "\nlayout " << layout << "\nentries "
     << c.table_size << "\n";
  for (std::size_t i = 0; i < c.table_size; ++i)
    os << exact_number(c.axis[0].feedforward[i], "feedforward.x") << " "
       << exact_number(c.axis[1].feedforward[i], "feedforward.y") << "\n";
  os << "end\n";
  return os.str();
}

}  // namespace pdilc
