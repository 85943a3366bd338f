#include "pdilc/export/linuxcnc_components.hpp"

#include <cctype>
#include <sstream>

#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/export/halcompile_text.hpp"
#include "pdilc/export/linuxcnc_names.hpp"
#include "pdilc/sim/closed_loop.hpp"

namespace pdilc {
namespace {

using halcompile::doc;
using halcompile::preamble;

std::string lit(double v, const std::string& what) { return exact_c_double(v, what); }

}  // namespace

std::string linuxcnc_plant_comp(const ExportedController& c, const Stage& stage) {
  const std::string u = c.position_unit();
  DiscreteStateSpace plant[2];
  for (int a = 0; a < 2; ++a)
    plant[a] = AxisLoop::from_axis(stage.axis(a), stage.ts_s, Stage::axis_name(a)).plant;
  std::ostringstream os;
  os << preamble(c, "HAL component pdilc_plant (halcompile source), the simulated stage")
     << "// For the closed-loop check (run.sh): the stage's plants exactly as pdilc simulates "
        "them on the\n"
     << "// exact path (zero-order hold, matrix exponential), in machine units [" << u
     << "]. Not for a real machine.\n"
     << "component " << linuxcnc::kPlantComponent << " \""
     << doc("pdilc's simulated stage " + c.stage_name + " for the closed-loop check") << "\";\n"
     << "description \""
     << doc("Both axes of the stage as pdilc simulates them: x_{k+1} = Ad x_k + Bd u_p(k), "
            "y(k) = C x_k + D u_p(k-1) (the output is sampled before the new input is applied), "
            "u_p(k) = u(k - d), from x_0 = 0 at the first period of each trial. It also sequences "
            "the trials: a rising edge of start begins one in that period, running (and the "
            "enables) is TRUE for exactly periods servo periods, and between trials the stage "
            "is held at rest at 0 (state, delay line and outputs zero). Ts = " +
            exact_number(c.ts_s, "ts_s") + " s: run it in a thread of exactly that period.")
     << "\";\n"
     << "pin in bit start \"a rising edge starts a trial in this period\";\n"
     << "pin in u32 periods \"servo periods per trial\";\n"
     << "pin out bit running \"TRUE in the periods of a trial (streamer, sampler, command "
        "gate)\";\n"
     << "pin out bit enable_x \"= running, for the machine's x-enable (pid.0.enable)\";\n"
     << "pin out bit enable_y \"= running, for the machine's y-enable (pid.1.enable)\";\n"
     << "pin out bit enable_ff \"= running, for the feedforward's enable\";\n"
     << "pin out u32 trials \"trials completed since loadrt\";\n"
     << "variable int run_on;\nvariable int prev_start;\nvariable long run_k;\n";
  for (int a = 0; a < 2; ++a) {
    const std::string x = Stage::axis_name(a);
    os << "pin in float u_" << x << " \"plant input of axis " << x
       << " [input units]: the controller output of this servo period\";\n";
  }
  for (int a = 0; a < 2; ++a) {
    const std::string x = Stage::axis_name(a);
    os << "pin out float pos_" << x << " \"position of axis " << x << " [" << u
       << "], sampled at the start of the period, before this period's input\";\n";
  }
  for (int a = 0; a < 2; ++a) {
    const std::string x = Stage::axis_name(a);
    if (plant[a].order() > 0)
      os << "variable double state_" << x << "[" << plant[a].order() << "];\n";
    os << "variable double up_prev_" << x << ";\n";
    const int d = stage.axis(a).delay_samples;
    if (d > 0)
      os << "variable double delay_" << x << "[" << d << "];\n"
         << "variable long delay_head_" << x << ";\n";
  }
  os << "function read \"first in the thread (as a driver's read): writes pos-x, pos-y of this "
        "period\";\n"
     << "function write \"last in the thread (as a driver's write): applies u-x, u-y over one "
        "period\";\n"
     << "license \"GPL\";\n"
     << "author \"pdilc export\";\n"
     << ";;\n";
  for (int a = 0; a < 2; ++a) {
    const std::string X = upper_case(Stage::axis_name(a));
    const DiscreteStateSpace& p = plant[a];
    const int n = p.order();
    const std::string k = std::string("plant ") + Stage::axis_name(a);
    os << "\n/* Axis " << Stage::axis_name(a) << ": order " << n << ", input delay "
       << stage.axis(a).delay_samples << " samples; C and D in " << u << " (pdilc's um divided by "
       << exact_number(c.um_per_unit, "um_per_unit") << "). */\n";
    if (n > 0) {
      os << "static const double " << X << "_AD[" << n << "][" << n << "] = {";
      for (int i = 0; i < n; ++i) {
        os << (i ? ", {" : "{");
        for (int j = 0; j < n; ++j) os << (j ? ", " : "") << lit(p.Ad(i, j), k + " Ad");
        os << "}";
      }
      os << "};\nstatic const double " << X << "_BD[" << n << "] = {";
      for (int i = 0; i < n; ++i) os << (i ? ", " : "") << lit(p.Bd(i), k + " Bd");
      os << "};\nstatic const double " << X << "_C[" << n << "] = {";
      for (int i = 0; i < n; ++i) os << (i ? ", " : "") << lit(p.C(i) / c.um_per_unit, k + " C");
      os << "};\n";
    }
    os << "static const double " << X << "_D = " << lit(p.D / c.um_per_unit, k + " D") << ";\n";
  }
  os << "\nFUNCTION(read) {\n  int i;\n  double y;\n  (void)i;\n"
     << "  if (!run_on && start && !prev_start) {\n    run_on = 1;\n    run_k = 0;\n  }\n"
     << "  prev_start = start;\n"
     << "  if (run_on && run_k >= (long)periods) {\n    run_on = 0;\n    ++trials;\n  }\n"
     << "  if (run_on) ++run_k;\n"
     << "  running = run_on;\n  enable_x = run_on;\n  enable_y = run_on;\n"
     << "  enable_ff = run_on;\n"
     << "  if (!run_on) { /* at rest between trials: the next one starts from x_0 = 0 */\n";
  for (int a = 0; a < 2; ++a) {
    const std::string x = Stage::axis_name(a);
    if (plant[a].order() > 0)
      os << "    for (i = 0; i < " << plant[a].order() << "; ++i) state_" << x << "[i] = 0.0;\n";
    const int d = stage.axis(a).delay_samples;
    if (d > 0)
      os << "    for (i = 0; i < " << d << "; ++i) delay_" << x << "[i] = 0.0;\n"
         << "    delay_head_" << x << " = 0;\n";
    os << "    up_prev_" << x << " = 0.0;\n";
  }
  os << "  }\n";
  for (int a = 0; a < 2; ++a) {
    const std::string x = Stage::axis_name(a), X = upper_case(x);
    os << "  y = 0.0;\n";
    if (plant[a].order() > 0)
      os << "  for (i = 0; i < " << plant[a].order() << "; ++i) y += " << X << "_C[i] * state_" << x
         << "[i];\n";
    os << "  pos_" << x << " = y + " << X << "_D * up_prev_" << x << ";\n";
  }
  os << "}\n\nFUNCTION(write) {\n  int i, j;\n  double up, acc;\n  (void)i, (void)j, (void)acc;\n"
     << "  if (!run_on) return; /* held at rest between trials */\n";
  for (int a = 0; a < 2; ++a) {
    const std::string x = Stage::axis_name(a), X = upper_case(x);
    const int n = plant[a].order(), d = stage.axis(a).delay_samples;
    os << "  {\n";
    if (d > 0)
      os << "    up = delay_" << x << "[delay_head_" << x << "]; /* u(k - " << d << ") */\n"
         << "    delay_" << x << "[delay_head_" << x << "] = u_" << x << ";\n"
         << "    delay_head_" << x << " = (delay_head_" << x << " + 1) % " << d << ";\n";
    else
      os << "    up = u_" << x << ";\n";
    if (n > 0) {
      os << "    double next[" << n << "];\n"
         << "    for (i = 0; i < " << n << "; ++i) {\n"
         << "      acc = 0.0;\n"
         << "      for (j = 0; j < " << n << "; ++j) acc += " << X << "_AD[i][j] * state_" << x
         << "[j];\n"
         << "      next[i] = acc + " << X << "_BD[i] * up;\n"
         << "    }\n"
         << "    for (i = 0; i < " << n << "; ++i) state_" << x << "[i] = next[i];\n";
    }
    os << "    up_prev_" << x << " = up;\n  }\n";
  }
  os << "}\n";
  return os.str();
}

}  // namespace pdilc
