#include "pdilc/export/linuxcnc_components.hpp"

#include <cctype>
#include <sstream>

#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/export/export_c_header.hpp"
#include "pdilc/export/export_header_text.hpp"
#include "pdilc/export/linuxcnc_names.hpp"
#include "pdilc/sim/closed_loop.hpp"

namespace pdilc {
namespace {

// Text for a halcompile "..." documentation string: printable ASCII without quotes or
// backslashes (which halcompile would interpret).
std::string doc(const std::string& s) {
  std::string out = ascii_comment_text(s);
  for (char& ch : out)
    if (ch == '"' || ch == '\\') ch = '\'';
  return out;
}

std::string lit(double v, const std::string& what) { return exact_c_double(v, what); }

// The provenance lines as // comments (halcompile accepts them in the declaration section).
std::string preamble(const ExportedController& c, const std::string& what) {
  return comment_block(export_preamble(c, what), "// ");
}

}  // namespace

std::string linuxcnc_ff_comp(const ExportedController& c, const std::string& name) {
  const std::string N = upper_case(name);
  const std::string u = c.position_unit();
  const std::string L = c.feedforward_unit();
  const bool pd = c.position_indexed();
  const std::string m = Stage::axis_name(c.master);
  const std::string ns = std::to_string(c.servo_period_ns);
  std::ostringstream os;
  os << preamble(c, "HAL component pdilc_ff (halcompile source)")
     << "// Install: halcompile --install " << linuxcnc::kFfComponent
     << ".comp (package linuxcnc-uspace-dev); " << name << ".hal loads it as\n"
     << "//   loadrt " << linuxcnc::kFfComponent << " names=" << linuxcnc::ff_instance(name)
     << " and connects it. The tables are constant arrays: nothing is read from a file.\n"
     << "component " << linuxcnc::kFfComponent << " \""
     << doc("learned feedforward of the pdilc-tuned controller of stage " + c.stage_name + " (" +
            to_string(c.controller) + ")")
     << "\";\n"
     << "description \""
     << doc(std::string("Outputs the learned feedforward [") + L + "] of both axes, " +
            (pd ? "PDILC's table exactly as pdilc applies it: a trial starts in the period in "
                  "which enable rises (sample 0); the rest before acts by the sample count until "
                  "the commanded master " +
                      m +
                      " leaves its start, the nodes by the master's "
                      "position (the master's table at its commanded position, the slave's at the "
                      "master's " +
                      (c.index == PdilcIndex::commanded ? "commanded" : "measured") +
                      " position; " +
                      (c.sample_grid() ? "linear interpolation between the nodes"
                                       : "a zero-order hold per grid cell") +
                      ", clamped at both ends), the rest after by the sample count since the "
                      "commanded master arrived at its end."
                : "one table sample per servo period from the period in which enable rises, "
                  "the last sample held after the end.") +
            " " + c.feedforward_entry() + ". The tables hold only at the servo period " + ns +
            " ns.")
     << "\";\n";
  if (pd) {
    os << "pin in float master_cmd \"commanded position of the master axis " << m << " [" << u
       << "] (joint." << c.master
       << ".motor-pos-cmd): the rests are timed by it and the master's table";
    if (c.index == PdilcIndex::commanded) os << " and the slave's";
    os << " are looked up here\";\n";
    if (c.index == PdilcIndex::measured)
      os << "pin in float master_pos \"measured position of the master axis " << m << " [" << u
         << "] (its feedback, joint." << c.master
         << ".motor-pos-fb): the slave's table is looked up here\";\n";
  }
  os << "pin in bit enable \""
     << (pd ? "TRUE: run the learned move, sample 0 of the trial in the first period with enable "
              "TRUE; FALSE: both outputs 0, and the next rise starts a new trial"
            : "TRUE: play the table, sample 0 in the first period with enable TRUE; FALSE: both "
              "outputs 0 and back to sample 0")
     << "\";\n";
  if (pd)
    os << "pin out unsigned sample \"the trial's sample count in this servo period (0 in the "
          "first period with enable TRUE)\";\n"
       << "pin out bit left_start \"TRUE from the sample at which the commanded master left its "
          "start (the rest before is over)\";\n"
       << "pin out bit arrived \"TRUE from the sample at which the commanded master arrived at "
          "its end (the rest after acts)\";\n";
  else
    os << "pin out unsigned sample \"the table sample output in this servo period\";\n";
  for (const ExportedAxis& a : c.axis)
    os << "pin out float out_" << a.name << " \"learned feedforward of axis " << a.name << " [" << L
       << "]\";\n";
  os << "pin out bit period_ok \"TRUE while the servo period is the tuned " << ns
     << " ns; at any other period both outputs stay 0\";\n";
  if (pd)
    os << "variable long trial_k;\nvariable long trial_k_start;\nvariable long trial_k_end;\n"
       << "variable int trial_on;\n";
  else
    os << "variable long next_sample;\n";
  os << "function _ \"" << (pd ? "the next sample of the trial" : "output the next table sample")
     << ": add it to servo-thread after motion-controller and before the pid\";\n"
     << "license \"GPL\";\n"
     << "author \"pdilc export\";\n"
     << ";;\n\n"
     << "#include \"rtapi_math.h\"\n\n"
     << "#define " << N << "_SERVO_PERIOD_NS " << ns << "L\n"
     << "/* um per " << u << ": the PDILC grid is kept in um, as pdilc has it. */\n"
     << "#define " << N << "_UM_PER_UNIT " << lit(c.um_per_unit, "um_per_unit") << "\n\n"
     << c_feedforward_block(c, name) << "\n"
     << "FUNCTION(_) {\n";
  if (pd) os << "  struct " << name << "_ff_trial t;\n";
  os << "  period_ok = period == " << N << "_SERVO_PERIOD_NS;\n"
     << "  if (!enable || !period_ok) {\n"
     << "    out_x = 0.0;\n"
     << "    out_y = 0.0;\n";
  if (pd) {
    os << "    sample = 0;\n    left_start = 0;\n    arrived = 0;\n    trial_on = 0;\n"
       << "    return;\n  }\n"
       << "  if (!trial_on) {\n"
       << "    " << name << "_ff_trial_begin(&t); /* the first period with enable TRUE */\n"
       << "    trial_on = 1;\n"
       << "  } else {\n"
       << "    t.k = trial_k;\n    t.k_start = trial_k_start;\n    t.k_end = trial_k_end;\n"
       << "  }\n"
       << "  " << name << "_ff_trial_step(&t, master_cmd);\n";
    for (const ExportedAxis& a : c.axis)
      os << "  out_" << a.name << " = " << name << "_ff_" << a.name << "_at(&t, "
         << (c.at_commanded(a) ? "master_cmd" : "master_pos") << ");\n";
    os << "  trial_k = t.k;\n  trial_k_start = t.k_start;\n  trial_k_end = t.k_end;\n"
       << "  sample = t.k > 2147483647L ? 2147483647u : (unsigned)t.k;\n"
       << "  left_start = t.k_start >= 0;\n"
       << "  arrived = t.k_end >= 0;\n";
  } else {
    os << "    sample = 0;\n    next_sample = 0;\n    return;\n  }\n"
       << "  sample = (unsigned)" << name << "_ff_index(next_sample);\n";
    for (const ExportedAxis& a : c.axis)
      os << "  out_" << a.name << " = " << name << "_ff_" << a.name << "_at_sample(next_sample);\n";
    os << "  if (next_sample < (long)" << N << "_FF_SAMPLES) ++next_sample; /* then held */\n";
  }
  os << "}\n";
  return os.str();
}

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
            "u_p(k) = u(k - d), from x_0 = 0 at the first period. Ts = " +
            exact_number(c.ts_s, "ts_s") + " s: run it in a thread of exactly that period.")
     << "\";\n";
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
  os << "\nFUNCTION(read) {\n  int i;\n  double y;\n  (void)i;\n";
  for (int a = 0; a < 2; ++a) {
    const std::string x = Stage::axis_name(a), X = upper_case(x);
    os << "  y = 0.0;\n";
    if (plant[a].order() > 0)
      os << "  for (i = 0; i < " << plant[a].order() << "; ++i) y += " << X << "_C[i] * state_" << x
         << "[i];\n";
    os << "  pos_" << x << " = y + " << X << "_D * up_prev_" << x << ";\n";
  }
  os << "}\n\nFUNCTION(write) {\n  int i, j;\n  double up, acc;\n  (void)i, (void)j, (void)acc;\n";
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
