#include "pdilc/export/linuxcnc_sim.hpp"

#include <cmath>
#include <sstream>

#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/export/export_header_text.hpp"
#include "pdilc/export/linuxcnc_components.hpp"
#include "pdilc/export/linuxcnc_names.hpp"
#include "pdilc/export/linuxcnc_sim_scripts.hpp"

namespace pdilc {
namespace {

using namespace linuxcnc;

std::string sim(const std::string& file) { return std::string(kSimDir) + "/" + file; }

// The HAL instances of the check (beside the export's own NAME-ff, NAME-ff-x, ...).
const char* const kPlant = kPlantInstance;
const char* const kRecorders[4] = {"pdilc-rec-pos-x", "pdilc-rec-pos-y", "pdilc-rec-u-x",
                                   "pdilc-rec-u-y"};
// The command gates: the reference between trials is 0 (the pid's previous command and error
// at a trial's start are those of rest, as in pdilc's trial).
const char* const kGates[2] = {"pdilc-cmd-x", "pdilc-cmd-y"};

std::string reference_stream(const ExportedController& c, const Trajectory& tr) {
  std::vector<std::string> head = export_preamble(c, "halstreamer data (the check's reference)");
  head.push_back("Line k (after these comments) = r_x r_y [" + std::string(c.position_unit()) +
                 "], the command of servo period k, t = k Ts; " + std::to_string(tr.size()) +
                 " lines: the trajectory \"" + ascii_comment_text(tr.name) + "\".");
  std::ostringstream os;
  os << comment_block(head, "# ");
  for (std::size_t k = 0; k < tr.size(); ++k)
    os << exact_number(tr.x[k] / c.um_per_unit, "reference x") << " "
       << exact_number(tr.y[k] / c.um_per_unit, "reference y") << "\n";
  return os.str();
}

std::string session_hal(const ExportedController& c, const std::string& name, std::size_t n) {
  const std::string u = c.position_unit();
  const std::string ff = ff_instance(name);
  std::vector<std::string> head = export_preamble(c, "LinuxCNC HAL file (closed-loop check)");
  head.push_back("");
  head.push_back("The HAL session of the closed-loop check: the exported controller (" + name +
                 ".hal as it is) in");
  head.push_back("LinuxCNC's servo thread, with the simulated stage " +
                 std::string(kPlantComponent) + " in place of the machine.");
  head.push_back("trial.hal (one trial) and learn.hal (K trials) source it; run.sh runs them.");
  head.push_back("The thread runs periods of " + std::to_string(c.servo_period_ns) +
                 " ns in this order: the plant's read (the driver's read),");
  head.push_back("the streamer and the command gates (the motion controller's command), " + name +
                 ".hal's functions,");
  head.push_back("the plant's write (the driver's write), the recorders. Between trials");
  head.push_back("everything rests: the plant holds 0, the pid and " + ff +
                 " are disabled, the command is 0.");
  head.push_back("A rising " + std::string(kPlant) +
                 ".start begins a trial: in that period (sample k = 0 of");
  head.push_back("pdilc's trial, from rest, pid reset) the plant enables them all for " +
                 std::to_string(n) + " periods.");
  std::ostringstream os;
  os << comment_block(head, "# ") << "\n";
  os << "loadrt threads name1=servo-thread period1=" << c.servo_period_ns << "\n"
     << "loadrt " << kPlantComponent << " names=" << kPlant << "\n"
     << "loadrt streamer depth=" << n + 1 << " cfg=ff\n"
     << "loadrt mux2 names=" << kGates[0] << "," << kGates[1] << "\n"
     << "loadrt scale names=" << kRecorders[0] << "," << kRecorders[1] << "," << kRecorders[2]
     << "," << kRecorders[3] << "\n"
     << "loadrt sampler depth=" << n + 1 << " cfg=ffff\n\n"
     << "addf " << kPlant << ".read servo-thread\n"
     << "addf streamer.0 servo-thread\n"
     << "addf " << kGates[0] << " servo-thread\n"
     << "addf " << kGates[1] << " servo-thread\n"
     << "source ../" << name << ".hal\n"
     << "addf " << kPlant << ".write servo-thread\n";
  for (const char* r : kRecorders) os << "addf " << r << " servo-thread\n";
  os << "addf sampler.0 servo-thread\n\n"
     << "# The trial sequencer: " << n << " periods per trial, everything enabled by the plant.\n"
     << "setp " << kPlant << ".periods " << n << "\n"
     << "net pdilc-running " << kPlant << ".running => streamer.0.enable sampler.0.enable "
     << kGates[0] << ".sel " << kGates[1] << ".sel\n"
     << "net " << axis_signal("x", "enable") << " " << kPlant << ".enable-x\n"
     << "net " << axis_signal("y", "enable") << " " << kPlant << ".enable-y\n"
     << "net " << ff_enable_signal(name) << " " << kPlant << ".enable-ff\n\n"
     << "# The machine's side of " << name << ".hal's signals [" << u
     << "]; the command is 0 between trials (mux2: in0 = 0).\n";
  for (int a = 0; a < 2; ++a) {
    const std::string x = Stage::axis_name(a);
    os << "net pdilc-ref-" << x << " streamer.0.pin." << a << " => " << kGates[a] << ".in1\n"
       << "net " << axis_signal(x, "pos-cmd") << " " << kGates[a] << ".out\n"
       << "net " << axis_signal(x, "pos-fb") << " " << kPlant << ".pos-" << x << " => "
       << kRecorders[a] << ".in\n"
       << "net " << axis_signal(x, "output") << " => " << kPlant << ".u-" << x << " "
       << kRecorders[2 + a] << ".in\n";
  }
  os << "\n# Recorded every period of a trial: pos-x, pos-y [" << u
     << "], u-x, u-y [input units], each times 2^" << kRecordScaleExponent
     << " (exact: a power of two),\n"
     << "# so that halsampler's 6 decimals hold every bit of the double.\n";
  const std::string scale = exact_number(std::ldexp(1.0, kRecordScaleExponent), "record scale");
  for (int i = 0; i < 4; ++i)
    os << "setp " << kRecorders[i] << ".gain " << scale << "\n"
       << "net pdilc-rec-" << i << " " << kRecorders[i] << ".out => sampler.0.pin." << i << "\n";
  os << "start\n";
  return os.str();
}

std::string trial_hal(const ExportedController& c, const std::string& name) {
  std::vector<std::string> head = export_preamble(c, "LinuxCNC HAL file (closed-loop check)");
  head.push_back("");
  head.push_back("One trial of the exported controller with the exported table ../" +
                 table_file(name) + ", recorded into");
  head.push_back(std::string(kRecord) + ". run.sh runs it: halrun -i ../" + name +
                 ".ini -f trial.hal.");
  return comment_block(head, "# ") + "\nsource " + kSessionHal + "\nloadusr -w sh " + kTrialScript +
         " ../" + table_file(name) + " " + kRecord + "\nstop\n";
}

std::string learn_hal(const ExportedController& c) {
  std::vector<std::string> head = export_preamble(c, "LinuxCNC HAL file (learning in HAL)");
  head.push_back("");
  head.push_back(
      "K learning trials in one HAL session: learn.sh runs it (run.sh --hal learn.hal).");
  return comment_block(head, "# ") + "\nsource " + kSessionHal + "\nloadusr -w sh " + kLearnTrials +
         "\nstop\n";
}

}  // namespace

std::vector<ExportedFile> linuxcnc_sim_files(const ExportedController& c, const Stage& stage,
                                             const Trajectory& tr, const std::string& name) {
  std::vector<ExportedFile> files;
  files.push_back({sim(std::string(kPlantComponent) + ".comp"),
                   "HAL component source: the simulated stage for the closed-loop check",
                   linuxcnc_plant_comp(c, stage)});
  files.push_back(
      {sim(kReferenceStream), "halstreamer data: the check's reference", reference_stream(c, tr)});
  files.push_back({sim(kSessionHal),
                   "LinuxCNC HAL file: the check's HAL session (controller and simulated stage)",
                   session_hal(c, name, tr.size())});
  files.push_back({sim(kTrialHal), "LinuxCNC HAL file: one trial of the closed-loop check",
                   trial_hal(c, name)});
  files.push_back(
      {sim(kLearnHal), "LinuxCNC HAL file: K learning trials in one session", learn_hal(c)});
  for (auto& f : linuxcnc_sim_scripts(c, name, tr.size())) files.push_back(std::move(f));
  return files;
}

}  // namespace pdilc
