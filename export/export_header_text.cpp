#include "pdilc/export/export_header_text.hpp"

#include "pdilc/base/number_text.hpp"

namespace pdilc {

std::string ascii_comment_text(const std::string& s) {
  std::string out;
  for (char ch : s) {
    const auto b = static_cast<unsigned char>(ch);
    out += (b >= 0x20 && b < 0x7f) ? ch : '?';
  }
  for (std::size_t p = out.find("*/"); p != std::string::npos; p = out.find("*/", p))
    out.replace(p, 2, "*?/");
  return out;
}

std::vector<std::string> export_preamble(const ExportedController& c, const std::string& what) {
  const std::string u = c.position_unit();
  const std::string f = exact_number(c.um_per_unit, "um_per_unit");
  std::vector<std::string> l;
  l.push_back("pdilc export: " + what + " for stage \"" + c.stage_name + "\"");
  l.push_back("Tuned config: " + c.source + " (" + TunedConfig::kKind + " v" +
              std::to_string(TunedConfig::kVersion) + ", created " +
              (c.created.empty() ? std::string("-") : c.created) + ")");
  l.push_back(std::string("Controller: ") + to_string(c.controller) + " (" +
              (c.position_indexed() ? "feedforward indexed by master position"
                                    : "feedforward indexed by time sample") +
              "), architecture " + to_string(c.architecture) + ", learned on \"" + c.trajectory +
              "\"");
  l.push_back("Units: position [" + u + "] (pdilc works in um: 1 " + u + " = " + f +
              " um, so every gain per " + u + " = the pdilc gain per um * " + f + "),");
  l.push_back("  time [s], controller output [input units] (the stage model's plant input units,");
  l.push_back("  unchanged), learned feedforward [" + c.feedforward_unit() + "].");
  l.push_back("Sample time: Ts = " + exact_number(c.ts_s, "ts_s") + " s (servo period " +
              std::to_string(c.servo_period_ns) + " ns" +
              (c.servo_period_rounded ? ", rounded to whole ns" : "") +
              "); the gains and tables hold only at this period.");
  l.push_back("Feedforward: " + c.feedforward_entry() + ".");
  for (auto& s : l) s = ascii_comment_text(s);
  return l;
}

std::string comment_block(const std::vector<std::string>& lines, const std::string& prefix) {
  std::string out;
  for (const auto& s : lines) {
    std::string p = prefix;
    // No trailing blanks on empty comment lines.
    if (s.empty())
      while (!p.empty() && p.back() == ' ') p.pop_back();
    out += p + s + "\n";
  }
  return out;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

}  // namespace pdilc
