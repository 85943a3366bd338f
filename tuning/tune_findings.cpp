// The report's first lines: what the reader must know before the table (which convergence was
// required, which parameters ended on a bound and why, what was widened, the noise floor, the
// worst trial on the way).
#include <sstream>

#include "pdilc/base/text_format.hpp"
#include "pdilc/tuning/tune.hpp"

namespace pdilc {

std::vector<std::string> tune_findings(const TuneOutcome& o) {
  std::vector<std::string> out;
  const auto num = [](double v) { return format_number("%.4g", v); };
  out.push_back(std::string("Required: ") +
                (o.settings.requirement == Requirement::rho
                     ? "rho < 1 only (eq. (23); --require rho): the transient is not bounded by "
                       "sigma"
                     : "monotonic convergence (sigma < 1, and rho < 1)") +
                (o.settings.max_transient > 0.0
                     ? "; worst trial <= " + num(o.settings.max_transient) + " x the first"
                     : std::string()));
  if (o.at_bounds.empty()) {
    out.push_back("No parameter ended on a bound of the search box.");
  } else {
    std::string s = "On a bound: ";
    for (std::size_t i = 0; i < o.at_bounds.size(); ++i)
      s += (i ? "; " : "") + o.at_bounds[i].summary();
    out.push_back(s);
  }
  if (!o.widened.empty()) {
    std::string s = "Widened (the box limited the optimum): ";
    for (std::size_t i = 0; i < o.widened.size(); ++i) s += (i ? "; " : "") + o.widened[i];
    out.push_back(s);
  }
  const Evaluation& b = o.search.best;
  if (b.noise_contour > 0.0)
    out.push_back("Measurement noise: expected converged contour RMS " + num(b.expected_contour) +
                  " µm = the noise-free limit " + num(b.rms_contour) + " µm and the noise floor " +
                  num(b.noise_contour) + " µm in quadrature (the objective)");
  if (!o.tuned_verification.history.empty())
    out.push_back("Feedback only (trial 0): " + num(o.feedback_only_rms) +
                  " µm; worst learning trial on the way: " + num(o.worst_trial_rms) +
                  " µm at trial " + std::to_string(o.worst_trial) + " (verification run)");
  return out;
}

}  // namespace pdilc
