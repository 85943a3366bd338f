#pragma once
// The provenance and unit lines every exported file starts with (as comments in the file's own
// syntax): what it was made from, its units with the conversion from pdilc's µm, the sample
// time, and where the learned feedforward enters the loop. ASCII only.
#include <string>
#include <vector>

#include "pdilc/export/exported_controller.hpp"

namespace pdilc {

// `what` names the file's content ("LinuxCNC HAL file", ...). One string per line, no prefix.
std::vector<std::string> export_preamble(const ExportedController& c, const std::string& what);
// `s` made safe for a comment in any of the exported syntaxes: every byte outside printable
// ASCII (newlines, UTF-8) becomes '?', and "*/" (which would end a C comment) becomes "*?/".
std::string ascii_comment_text(const std::string& s);
// Prefixes each line with `prefix` ("# ", " * ", ...) and ends each with '\n'.
std::string comment_block(const std::vector<std::string>& lines, const std::string& prefix);
// `s` with every `from` replaced by `to` (the @PLACEHOLDER@s of the exported scripts).
std::string replace_all(std::string s, const std::string& from, const std::string& to);

}  // namespace pdilc
