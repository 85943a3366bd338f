#include "pdilc/export/export_linuxcnc.hpp"

#include <sstream>

#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/export/export_header_text.hpp"
#include "pdilc/export/linuxcnc_names.hpp"

namespace pdilc {
namespace {

std::string num(double v, const std::string& what) { return exact_c_double(v, what); }

std::string axis_role(const ExportedController& c, const ExportedAxis& a) {
  if (!c.position_indexed()) return "axis " + a.name;
  return "axis " + a.name + (a.is_master ? " (PDILC master)" : " (PDILC slave)");
}

// The lines of the loop-form explanation shared by the INI and HAL comments.
std::vector<std::string> loop_form_lines() {
  return {
      "Loop form: pdilc's u(k) = Kp e(k) + Ki Ts sum_{i<=k} e(i) + Kd (e(k) - e(k-1))/Ts + ff(k),",
      "  e(k) = r(k) - y(k), is LinuxCNC's pid: output = Pgain*error + Igain*errorI + Dgain*errorD",
      "  with errorI += error*period and errorD = (error - previous error)/period, when",
      "  error-previous-target is FALSE (NAME.hal sets it; with TRUE, the LinuxCNC 2.9 default,",
      "  P and I would use the previous period's command while D uses the current one).",
      "  FF0, FF1, FF2, BIAS and DEADBAND are 0: pdilc's loop has none of them; the learned",
      "  feedforward takes the place of the command feedforward terms.",
  };
}

std::string replace_name(std::string s, const std::string& name) {
  for (std::size_t p = s.find("NAME"); p != std::string::npos; p = s.find("NAME", p + name.size()))
    s.replace(p, 4, name);
  return s;
}

}  // namespace

std::string linuxcnc_ini(const ExportedController& c, const std::string& name) {
  const std::string u = c.position_unit();
  const std::string f = exact_number(c.um_per_unit, "um_per_unit");
  std::vector<std::string> head = export_preamble(c, "LinuxCNC INI fragment");
  head.push_back("");
  head.push_back("Merge these entries into your machine's INI file; " + name +
                 ".hal reads them as");
  head.push_back("[JOINT_0]P etc. Joint 0 = axis x, joint 1 = axis y.");
  head.push_back(std::string("Machine units: [TRAJ]LINEAR_UNITS = ") + to_string(c.units) +
                 " (and [JOINT_n]UNITS of the joints).");
  for (const auto& s : loop_form_lines()) head.push_back(replace_name(s, name));
  std::ostringstream os;
  os << comment_block(head, "# ") << "\n";
  os << "[EMCMOT]\n"
     << "# Servo thread period [ns] = the pdilc sample time Ts = " << exact_number(c.ts_s, "ts_s")
     << " s" << (c.servo_period_rounded ? " (rounded to whole ns)" : "") << ".\n"
     << "SERVO_PERIOD = " << c.servo_period_ns << "\n";
  for (const ExportedAxis& a : c.axis) {
    const std::string k = "axis " + a.name;
    os << "\n[JOINT_" << a.joint << "]\n"
       << "# " << axis_role(c, a) << ": feedback PID in LinuxCNC's pid form (" << name
       << ".hal: pid." << a.joint << ").\n"
       << "# P: proportional gain [" << c.feedback_gain_unit('p') << "] = Kp "
       << exact_number(a.feedback_native.kp, k + " kp") << " [input units/um] * " << f << "\n"
       << "P = " << num(a.feedback.kp, k + " kp") << "\n"
       << "# I: integral gain [" << c.feedback_gain_unit('i') << "] = Ki "
       << exact_number(a.feedback_native.ki, k + " ki") << " [input units/(um s)] * " << f << "\n"
       << "I = " << num(a.feedback.ki, k + " ki") << "\n"
       << "# D: derivative gain [" << c.feedback_gain_unit('d') << "] = Kd "
       << exact_number(a.feedback_native.kd, k + " kd") << " [input units s/um] * " << f << "\n"
       << "D = " << num(a.feedback.kd, k + " kd") << "\n"
       << "# FF0 [input units/" << u << "], FF1 [input units s/" << u << "], FF2 [input units s^2/"
       << u << "]: 0, pdilc's loop has no command feedforward\n"
       << "FF0 = 0.0\nFF1 = 0.0\nFF2 = 0.0\n"
       << "# BIAS [input units] and DEADBAND [" << u << "]: 0, none in pdilc's loop\n"
       << "BIAS = 0.0\nDEADBAND = 0.0\n";
    if (a.u_limit) {
      os << "# MAX_OUTPUT [input units]: the stage's actuator limit u_limit (pid's maxoutput "
            "limits the\n"
         << "# PID output; in the parallel architecture limit the sum with the feedforward too)\n"
         << "MAX_OUTPUT = " << num(*a.u_limit, k + " u_limit") << "\n";
    } else {
      os << "# MAX_OUTPUT: not set, the stage model has no actuator limit (u_limit); pid's "
            "default\n"
         << "# maxoutput 0 means no limit. Add MAX_OUTPUT here and in " << name
         << ".hal for your amplifier.\n";
    }
    if (a.delay_samples > 0)
      os << "# The model has an input delay of " << a.delay_samples
         << " servo period(s) between the pid output and the plant.\n";
  }
  os << "\n[PDILC]\n"
     << "# The learned feedforward's table file: " << name << ".hal's " << linuxcnc::kLoader
     << " line loads it into\n"
     << "# " << linuxcnc::ff_instance(name)
     << " (played from the next trial start); load a new one the same way after each trial.\n"
     << "TABLE = " << linuxcnc::table_file(name) << "\n";
  if (c.position_indexed()) {
    const std::string m = Stage::axis_name(c.master);
    os << "# Where the trajectory runs on this machine [" << u << "]: the master " << m
       << "'s machine position minus\n"
       << "# its position in the tuned trajectory (which starts at " << m << " = "
       << exact_number(c.master_start, "master start") << " " << u << "), i.e. the work offset\n"
       << "# of the part program. The table is looked up at master position - MASTER_OFFSET.\n"
       << "MASTER_OFFSET = 0.0\n";
  }
  return os.str();
}

void validate_for_linuxcnc(const ExportedController& c, const std::string& source) {
  require(c.units != MachineUnits::um, "--machine-units um: LinuxCNC works in machine units mm or ",
          "inch ([TRAJ]LINEAR_UNITS), and so do its pid gains and the component ",
          linuxcnc::kFfComponent,
          ".comp: export the linuxcnc format with --machine-units mm or inch");
  require(!c.servo_period_rounded, source, ": stage.ts_s = ", exact_number(c.ts_s, "ts_s"),
          " s is not a whole number of nanoseconds: LinuxCNC's servo period ",
          "([EMCMOT]SERVO_PERIOD) is, and its pid and ", linuxcnc::kFfComponent,
          " would run at another period than the one tuned (tune at a whole-ns sample time)");
  require(c.table_size <= linuxcnc::kMaxComponentTable, source, ": feedforward: ", c.table_size,
          " entries per axis: ", linuxcnc::kFfComponent, ".comp holds at most ",
          linuxcnc::kMaxComponentTable,
          " (two tables per axis in HAL's shared memory, which LinuxCNC 2.9 sizes at 1 MiB for "
          "the whole machine): use a coarser grid step or a shorter trajectory");
}

std::string linuxcnc_hal(const ExportedController& c, const std::string& name) {
  using namespace linuxcnc;
  const std::string u = c.position_unit();
  const bool par = c.architecture == Architecture::parallel;
  const std::string ff = ff_instance(name);
  const std::string enable = ff_enable_signal(name);
  std::vector<std::string> head =
      export_preamble(c, "LinuxCNC HAL file (feedback PID and learned feedforward)");
  head.push_back(
      "Add the functions to a thread of exactly the servo period, [EMCMOT]SERVO_PERIOD =");
  head.push_back(
      "  " + std::to_string(c.servo_period_ns) +
      " ns (servo-thread): LinuxCNC's pid uses the thread period in errorI and errorD as");
  head.push_back("  pdilc uses Ts, and " + std::string(kFfComponent) +
                 " outputs 0 at any other period.");
  for (const auto& s : loop_form_lines()) head.push_back(replace_name(s, name));
  head.push_back("The values come from the INI fragment " + name + ".ini: load this file with it");
  head.push_back("  (halrun -i " + name + ".ini -f " + name + ".hal, or HALFILE = " + name +
                 ".hal in the machine INI");
  head.push_back("  after merging " + name +
                 ".ini into it). pid.0 = joint 0 = axis x, pid.1 = joint 1 = axis y.");
  head.push_back(
      "If your HAL already loads pid or sum2, merge the loadrt lines instead of loading "
      "them twice,");
  head.push_back("  and remove your own pid loops of these joints.");
  head.push_back(std::string("Needs the component ") + kFfComponent + " (" + kFfComponent +
                 ".comp beside this file), installed once with");
  head.push_back(std::string("  halcompile --install ") + kFfComponent +
                 ".comp   (package linuxcnc-uspace-dev; root or sudo), and its table loader with");
  head.push_back(std::string("  halcompile --install --userspace ") + kLoader + ".c");
  std::ostringstream os;
  os << comment_block(head, "# ") << "\n";
  os << "loadrt pid num_chan=2\n"
     << "# The learned feedforward (" << c.feedforward_entry() << ").\n"
     << "loadrt " << kFfComponent << " names=" << ff << "\n"
     << "loadrt sum2 names=" << ff_sum(name, "x") << "," << ff_sum(name, "y") << "\n\n"
     << "# Servo thread order (addf appends): source this file after the lines that add the "
        "driver's\n"
     << "# read, motion-command-handler and motion-controller to servo-thread, and before the "
        "driver's\n"
     << "# write. " << ff << " reads this period's command and feedback and must run before "
     << (par ? "the pid;\n# the sums add its output to the pid output after the pid:\n"
             : "the sums,\n# which add its output to the command before the pid:\n")
     << "#   read, motion, " << ff << ", "
     << (par ? "pid.0, pid.1, " + ff_sum(name, "x") + ", " + ff_sum(name, "y")
             : ff_sum(name, "x") + ", " + ff_sum(name, "y") + ", pid.0, pid.1")
     << ", write\n"
     << "addf " << ff << " servo-thread\n";
  const std::string sums =
      "addf " + ff_sum(name, "x") + " servo-thread\naddf " + ff_sum(name, "y") + " servo-thread\n";
  if (!par) os << sums;
  os << "addf pid.0.do-pid-calcs servo-thread\n"
     << "addf pid.1.do-pid-calcs servo-thread\n";
  if (par) os << sums;
  for (const ExportedAxis& a : c.axis) {
    const std::string p = "pid." + std::to_string(a.joint) + ".";
    const std::string j = "[JOINT_" + std::to_string(a.joint) + "]";
    const std::string k = "axis " + a.name;
    os << "\n# joint " << a.joint << " = " << axis_role(c, a) << "\n"
       << "# Pgain = " << exact_number(a.feedback.kp, k + " kp") << " " << c.feedback_gain_unit('p')
       << "\n"
       << "setp " << p << "Pgain " << j << "P\n"
       << "# Igain = " << exact_number(a.feedback.ki, k + " ki") << " " << c.feedback_gain_unit('i')
       << "\n"
       << "setp " << p << "Igain " << j << "I\n"
       << "# Dgain = " << exact_number(a.feedback.kd, k + " kd") << " " << c.feedback_gain_unit('d')
       << "\n"
       << "setp " << p << "Dgain " << j << "D\n"
       << "# FF0, FF1, FF2, bias, deadband = 0 (none in pdilc's loop)\n"
       << "setp " << p << "FF0 " << j << "FF0\n"
       << "setp " << p << "FF1 " << j << "FF1\n"
       << "setp " << p << "FF2 " << j << "FF2\n"
       << "setp " << p << "bias " << j << "BIAS\n"
       << "setp " << p << "deadband " << j << "DEADBAND\n";
    if (a.u_limit)
      os << "# maxoutput = u_limit = " << exact_number(*a.u_limit, k + " u_limit")
         << " input units\n"
         << "setp " << p << "maxoutput " << j << "MAX_OUTPUT\n";
    else
      os << "# maxoutput not set: the stage model has no u_limit (pid's default 0 = no limit)\n";
    os << "# error = command - feedback of this period, as pdilc's e(k) = r(k) - y(k)\n"
       << "setp " << p << "error-previous-target 0\n";
  }
  os << "\n# Wiring. This file connects to these signals, which your HAL provides (axis x shown; y "
        "alike\n"
     << "# with joint.1), positions in " << u << ":\n"
     << "#   net x-pos-cmd  joint.0.motor-pos-cmd                        pdilc's r(k)\n"
     << "#   net x-pos-fb   <encoder position> => joint.0.motor-pos-fb   pdilc's y(k)\n"
     << "#   net x-enable   joint.0.amp-enable-out\n"
     << "#   net x-output   => <DAC or PWM value>   (scaled so that 1 output = 1 plant input unit "
        "of the model)\n"
     << "#   net " << enable
     << " <a bit, e.g. motion.digital-out-00>   switches the feedforward on\n"
     << "# "
     << (c.position_indexed()
             ? "PDILC: set " + enable +
                   " TRUE in the servo period in which the learned move starts, with the\n"
                   "# master at its start (sample k = 0 of the trial: the rest before is timed "
                   "from there; e.g. M64 P0\n# just before the move), and FALSE after it: the "
                   "next rise starts a new trial."
             : "Time-indexed table: set " + enable +
                   " TRUE in the servo period in which the trajectory starts\n"
                   "# (sample k = 0; e.g. M64 P0 just before the move) and FALSE after it.")
     << "\n";
  if (par)
    os << "# pid.N.maxoutput limits the PID part only; the learned feedforward is added after it, "
          "so\n"
       << "# limit the sum as well (e.g. limit1 after the sum) where the actuator saturates. "
          "LinuxCNC's\n"
       << "# pid stops integrating while saturated; pdilc's simulation has no such anti-windup.\n";
  for (const ExportedAxis& a : c.axis) {
    const std::string p = "pid." + std::to_string(a.joint);
    const std::string sum = ff_sum(name, a.name);
    const std::string cmd = axis_signal(a.name, "pos-cmd"), fb = axis_signal(a.name, "pos-fb");
    os << "\n# axis " << a.name << ": u = " << (par ? "pid output + ff" : "pid output") << ", ff ["
       << c.feedforward_unit() << "] = " << ff << ".out-" << a.name
       << (par ? "" : " added to the command") << "\n";
    if (par)
      os << "net " << cmd << " => " << p << ".command\n";
    else
      os << "net " << cmd << " => " << sum << ".in0\n"
         << "net " << name << "-" << a.name << "-cmd-ff " << sum << ".out => " << p << ".command\n";
    os << "net " << fb << " => " << p << ".feedback\n"
       << "net " << axis_signal(a.name, "enable") << " => " << p << ".enable\n"
       << "net " << name << "-" << a.name << "-ff " << ff << ".out-" << a.name << " => " << sum
       << ".in1\n";
    if (par)
      os << "net " << name << "-" << a.name << "-pid-out " << p << ".output => " << sum << ".in0\n"
         << "net " << axis_signal(a.name, "output") << " " << sum << ".out\n";
    else
      os << "net " << axis_signal(a.name, "output") << " " << p << ".output\n";
  }
  const std::string m = Stage::axis_name(c.master);
  os << "\n# " << ff << " ";
  if (c.position_indexed()) {
    os << "times the rests by the master " << m << "'s commanded position and looks the tables "
       << "up at its\n# position, as pdilc does: the master's table at its commanded position, "
       << "the slave's at the\n# master's "
       << (c.index == PdilcIndex::commanded ? "commanded" : "measured") << " position.\n"
       << "net " << axis_signal(m, "pos-cmd") << " => " << ff << ".master-cmd\n";
    if (c.index == PdilcIndex::measured)
      os << "net " << axis_signal(m, "pos-fb") << " => " << ff << ".master-pos\n";
  } else {
    os << "plays the table one sample per servo period from the period in which " << enable
       << "\n# rises (its pin " << ff << ".sample shows the sample played).\n";
  }
  os << "net " << enable << " => " << ff << ".enable\n";
  if (c.position_indexed())
    os << "# The lookup is relative to the trajectory: position - master-offset ([PDILC]"
          "MASTER_OFFSET,\n# the work offset of the master), read at each trial's start.\n"
       << "setp " << ff << ".master-offset [PDILC]MASTER_OFFSET\n";
  os << "\n# The tables are data: " << ff << " plays zeros until " << kLoader
     << " loads a table file, and a loaded\n"
     << "# table becomes the played one at the next trial start (" << ff
     << ".table-pending, .tables-swapped).\n"
     << "# The loader needs the servo thread running: put this line in a HAL file that runs "
        "after the\n"
     << "# threads start (POSTGUI_HALFILE), or run it with halcmd while the machine is idle; "
        "again after\n"
     << "# each pdilc learn (pdilc export NEXT writes the next " << table_file(name) << "):\n"
     << "#   loadusr -w " << kLoader << " " << ff << " [PDILC]TABLE\n";
  return os.str();
}

}  // namespace pdilc
