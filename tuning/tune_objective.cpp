#include "pdilc/tuning/tune_objective.hpp"

#include <cerrno>
#include <cstdlib>

#include "pdilc/base/error.hpp"

namespace pdilc {

TuneObjective TuneObjective::parse(const std::string& text, int max_iterations) {
  TuneObjective o;
  if (text == "converged") return o;
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  const auto bad = [&](const std::string& why) {
    fail("--objective ", text, ": ", why,
         " (expected converged, at:J or mean:J with J an integer 1..", max_iterations, ")");
  };
  if (kind != "at" && kind != "mean") bad("unknown objective \"" + kind + "\"");
  if (colon == std::string::npos || colon + 1 == text.size()) bad("J is missing");
  const std::string j = text.substr(colon + 1);
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(j.c_str(), &end, 10);
  if (end == j.c_str() || *end != '\0' || errno == ERANGE) bad("J = " + j + " is not an integer");
  if (v < 1 || v > max_iterations) bad("J = " + j + " is out of range");
  o.kind = kind == "at" ? ObjectiveKind::at : ObjectiveKind::mean;
  o.iterations = static_cast<int>(v);
  return o;
}

std::string TuneObjective::to_string() const {
  switch (kind) {
    case ObjectiveKind::converged:
      return "converged";
    case ObjectiveKind::at:
      return "at:" + std::to_string(iterations);
    case ObjectiveKind::mean:
      return "mean:" + std::to_string(iterations);
  }
  return "converged";
}

}  // namespace pdilc
