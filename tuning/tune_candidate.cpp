#include "pdilc/tuning/tune_candidate.hpp"

#include <sstream>

namespace pdilc {

QFilterSpec TuneCandidate::q_spec() const {
  QFilterSpec q;
  q.forgetting = q_forgetting;
  if (q_cutoff_hz > 0.0) {
    q.kind = QFilterSpec::Kind::lowpass;
    q.order = q_order;
    q.cutoff_hz = q_cutoff_hz;
  } else if (q_forgetting < 1.0) {
    q.kind = QFilterSpec::Kind::forgetting;
  }
  return q;
}

std::string TuneCandidate::describe() const {
  std::ostringstream os;
  os.precision(5);
  for (int a = 0; a < 2; ++a)
    os << (a ? "; " : "") << (a == 0 ? "x" : "y") << ": feedback " << feedback[a].kp << "/"
       << feedback[a].ki << "/" << feedback[a].kd << ", learning " << learning[a].kp << "/"
       << learning[a].ki << "/" << learning[a].kd;
  if (contour)
    os << "; contour learning " << contour->kp << "/" << contour->ki << "/" << contour->kd;
  os << "; " << to_string(architecture) << ", m = " << lead << ", Q = " << q_spec().to_string();
  if (dx_um) os << ", dx = " << *dx_um << " µm";
  return os.str();
}

}  // namespace pdilc
