#pragma once
// What `pdilc tune` minimises (--objective): the contour RMS of the learning limit (the
// converged value, the default), after J iterations (at:J), or averaged over iterations 1..J
// (mean:J, which rewards fast learning as well).
#include <string>

namespace pdilc {

enum class ObjectiveKind { converged, at, mean };

struct TuneObjective {
  ObjectiveKind kind = ObjectiveKind::converged;
  int iterations = 0;  // J of at:J and mean:J (0 for converged)
  // "converged" | "at:J" | "mean:J" with an integer 1 <= J <= max_iterations; throws
  // pdilc::Error "--objective TEXT: expected ..." otherwise.
  static TuneObjective parse(const std::string& text, int max_iterations);
  std::string to_string() const;  // the form parse() reads
};

}  // namespace pdilc
