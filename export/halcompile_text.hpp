#pragma once
// Text pieces every halcompile source of an export shares (linuxcnc_components.hpp).
#include <string>

#include "pdilc/export/export_header_text.hpp"
#include "pdilc/export/exported_controller.hpp"

namespace pdilc::halcompile {

// Text for a halcompile "..." documentation string: printable ASCII without quotes or
// backslashes (which halcompile would interpret).
inline std::string doc(const std::string& s) {
  std::string out = ascii_comment_text(s);
  for (char& ch : out)
    if (ch == '"' || ch == '\\') ch = '\'';
  return out;
}

// The provenance lines as // comments (halcompile accepts them in the declaration section).
inline std::string preamble(const ExportedController& c, const std::string& what) {
  return comment_block(export_preamble(c, what), "// ");
}

}  // namespace pdilc::halcompile
