#include "pdilc/export/linuxcnc_sim.hpp"

#include <cmath>
#include <sstream>

#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/export/export_header_text.hpp"
#include "pdilc/export/linuxcnc_components.hpp"
#include "pdilc/export/linuxcnc_names.hpp"

namespace pdilc {
namespace {

using namespace linuxcnc;

std::string sim(const std::string& file) { return std::string(kSimDir) + "/" + file; }

// The HAL instances of the check (beside the export's own NAME-ff, NAME-ff-x, ...).
const char* const kPlant = "pdilc-plant";
const char* const kRecorders[4] = {"pdilc-rec-pos-x", "pdilc-rec-pos-y", "pdilc-rec-u-x",
                                   "pdilc-rec-u-y"};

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

std::string trial_hal(const ExportedController& c, const std::string& name, std::size_t n) {
  const std::string u = c.position_unit();
  std::vector<std::string> head = export_preamble(c, "LinuxCNC HAL file (closed-loop check)");
  head.push_back("");
  head.push_back("One trial of the exported controller (" + name +
                 ".hal as it is) in LinuxCNC's servo thread, with");
  head.push_back("the simulated stage " + std::string(kPlantComponent) +
                 " in place of the machine. run.sh runs it: halrun -i ../" + name +
                 ".ini -f trial.hal.");
  head.push_back("The thread runs " + std::to_string(n) + " periods of " +
                 std::to_string(c.servo_period_ns) +
                 " ns in this order: the plant's read (the driver's read),");
  head.push_back("the streamer (the motion controller's command), " + name +
                 ".hal's functions, the plant's write");
  head.push_back(
      "(the driver's write), the recorders. Every component starts at the first period: that "
      "is");
  head.push_back("sample k = 0 of pdilc's trial (from rest, pid reset, feedforward enabled).");
  std::ostringstream os;
  os << comment_block(head, "# ") << "\n";
  os << "loadrt threads name1=servo-thread period1=" << c.servo_period_ns << "\n"
     << "loadrt " << kPlantComponent << " names=" << kPlant << "\n"
     << "loadrt streamer depth=" << n + 1 << " cfg=ff\n"
     << "loadrt scale names=" << kRecorders[0] << "," << kRecorders[1] << "," << kRecorders[2]
     << "," << kRecorders[3] << "\n"
     << "loadrt sampler depth=" << n + 1 << " cfg=ffff\n\n"
     << "addf " << kPlant << ".read servo-thread\n"
     << "addf streamer.0 servo-thread\n"
     << "source ../" << name << ".hal\n"
     << "addf " << kPlant << ".write servo-thread\n";
  for (const char* r : kRecorders) os << "addf " << r << " servo-thread\n";
  os << "addf sampler.0 servo-thread\n\n"
     << "# The machine's side of " << name << ".hal's signals [" << u << "].\n";
  for (int a = 0; a < 2; ++a) {
    const std::string x = Stage::axis_name(a);
    os << "net " << axis_signal(x, "pos-cmd") << " streamer.0.pin." << a << "\n"
       << "net " << axis_signal(x, "pos-fb") << " " << kPlant << ".pos-" << x << " => "
       << kRecorders[a] << ".in\n"
       << "net " << axis_signal(x, "output") << " => " << kPlant << ".u-" << x << " "
       << kRecorders[2 + a] << ".in\n"
       << "sets " << axis_signal(x, "enable") << " 1\n";
  }
  os << "sets " << ff_enable_signal(name) << " 1\n\n"
     << "# Recorded every period: pos-x, pos-y [" << u << "], u-x, u-y [input units], each times 2^"
     << kRecordScaleExponent << " (exact: a power of two),\n"
     << "# so that halsampler's 6 decimals hold every bit of the double.\n";
  const std::string scale = exact_number(std::ldexp(1.0, kRecordScaleExponent), "record scale");
  for (int i = 0; i < 4; ++i)
    os << "setp " << kRecorders[i] << ".gain " << scale << "\n"
       << "net pdilc-rec-" << i << " " << kRecorders[i] << ".out => sampler.0.pin." << i << "\n";
  os << "\n# The reference goes into the streamer's FIFO before the thread starts; record.sh "
        "reads\n"
     << "# exactly " << n << " periods from the sampler, then the thread stops.\n"
     << "loadusr -w halstreamer " << kReferenceStream << "\n"
     << "start\n"
     << "loadusr -w sh record.sh\n"
     << "stop\n";
  return os.str();
}

std::string record_sh(const ExportedController& c, std::size_t n) {
  std::vector<std::string> head = export_preamble(c, "the closed-loop check's recorder");
  head.push_back("");
  head.push_back("Run by trial.hal (halcmd's loadusr passes no shell redirection): the first " +
                 std::to_string(n) + " servo");
  head.push_back("periods of the sampler's FIFO, numbered (-t), into " + std::string(kRecord) +
                 ".");
  return comment_block(head, "# ") + "halsampler -t -n " + std::to_string(n) + " > " + kRecord +
         "\n";
}

// The script's body; @SAMPLES@, @TIMEOUT@, @INI@, @LOCK@, @FF@ and @PLANT@ are filled in.
const char* const kRunBody = R"SH(set -eu
cd "$(dirname "$0")"
samples=@SAMPLES@
timeout_s=@TIMEOUT@
ini=@INI@
lock=@LOCK@
reset=0
case "${1:-}" in
  --reset) reset=1 ;;
  "") ;;
  *) echo "run.sh: unknown option '$1' (expected --reset)" >&2; exit 2 ;;
esac
fail() { echo "run.sh: $*" >&2; exit 1; }
for tool in halrun halcmd halsampler halstreamer halcompile make flock ipcs timeout; do
  command -v "$tool" >/dev/null 2>&1 || fail "$tool not found: the check needs LinuxCNC's HAL \
and halcompile (Debian 12: apt-get install linuxcnc-uspace linuxcnc-uspace-dev build-essential)"
done

started=0
installing=0
home=""
modules=""
cleanup() {
  status=$?
  if [ "$started" = 1 ]; then halrun -U >/dev/null 2>&1 || true; fi
  if [ "$installing" = 1 ]; then
    for m in @FF@ @PLANT@; do
      if [ -e "build/$m.so.before" ]; then cp -p "build/$m.so.before" "$modules/$m.so"
      else rm -f "$modules/$m.so"; fi
    done
  fi
  if [ -n "$home" ]; then rm -rf "$home"; fi
  exit "$status"
}
trap cleanup EXIT
trap 'exit 1' INT TERM

rm -rf build hal_record.txt
mkdir build
( cd build && halcompile --compile ../../@FF@.comp && halcompile --compile ../@PLANT@.comp ) \
  >build/compile.log 2>&1 || fail "halcompile failed: $(tail -n 1 build/compile.log) (log: \
sim/build/compile.log)"
modules=$(printf 'include %s\npdilc-rtlibdir:\n\t@echo $(RTLIBDIR)\n' "$(halcompile --print-modinc)" \
  | make -s -f - pdilc-rtlibdir)
[ -d "$modules" ] || fail "LinuxCNC's module directory '$modules' does not exist"

# As root, LinuxCNC's uspace HAL runs its realtime process as RTAPI_UID, with a HOME it can write.
if [ "$(id -u)" = 0 ]; then
  RTAPI_UID=${RTAPI_UID:-$(id -u nobody)}
  export RTAPI_UID
  home=$(mktemp -d /tmp/pdilc-hal-home.XXXXXX)
  chmod 777 "$home"
  HOME=$home
  export HOME
fi

# One HAL session at a time: HAL's shared memory (key 0x48414c32) is global.
exec 9>>"$lock"
flock 9
if ipcs -m | grep -qi 0x48414c32; then
  [ "$reset" = 1 ] || fail "a HAL session is running (LinuxCNC or halrun): stop it, or pass \
--reset (pdilc export: --reset-hal) to stop one that a crashed run left behind"
  halrun -U >/dev/null 2>&1 || true
fi
for m in @FF@ @PLANT@; do
  if [ -e "$modules/$m.so" ]; then cp -p "$modules/$m.so" "build/$m.so.before"; fi
done
installing=1
cp build/@FF@.so build/@PLANT@.so "$modules/" 2>build/install.log || fail "cannot install the \
components into $modules: $(head -n 1 build/install.log) (LinuxCNC loads realtime components \
only from there: run as root)"

started=1
rc=0
timeout "$timeout_s" halrun -i "$ini" -f trial.hal >build/halrun.log 2>&1 || rc=$?
[ "$rc" = 0 ] || fail "halrun failed (exit $rc): $(grep -i -m 1 error build/halrun.log || \
tail -n 1 build/halrun.log) (log: sim/build/halrun.log)"
lines=$(wc -l <hal_record.txt)
[ "$lines" = "$samples" ] || fail "hal_record.txt has $lines lines: expected $samples, one per \
servo period"
echo "run.sh: recorded $samples servo periods in sim/hal_record.txt"
)SH";

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

std::string run_sh(const ExportedController& c, const std::string& name, std::size_t n) {
  const double trial_s = static_cast<double>(n) * c.ts_s;
  const long timeout_s = 60 + static_cast<long>(std::ceil(5.0 * trial_s));
  std::vector<std::string> head = export_preamble(c, "closed-loop check in LinuxCNC's HAL");
  head.push_back("");
  head.push_back("Usage: sh run.sh [--reset]");
  head.push_back("Compiles ../" + std::string(kFfComponent) + ".comp and " + kPlantComponent +
                 ".comp with halcompile into build/, installs both");
  head.push_back(
      "into LinuxCNC's module directory for the session (root needed, as for halcompile "
      "--install;");
  head.push_back("a copy installed before is put back afterwards), runs one trial (" +
                 std::to_string(n) + " servo periods of " + std::to_string(c.servo_period_ns) +
                 " ns)");
  head.push_back(
      "of trial.hal in halrun and writes hal_record.txt. `pdilc export CONFIG --out DIR");
  head.push_back(
      "--check-linuxcnc` runs this script and compares the record with pdilc's simulation of");
  head.push_back(
      "the same trial. HAL must be free: a running session (LinuxCNC, halrun) stops the check;");
  head.push_back(
      "--reset stops one that a crashed run left behind. Never use --reset on a running "
      "machine.");
  std::string body = kRunBody;
  body = replace_all(body, "@SAMPLES@", std::to_string(n));
  body = replace_all(body, "@TIMEOUT@", std::to_string(timeout_s));
  body = replace_all(body, "@INI@", "../" + name + ".ini");
  body = replace_all(body, "@LOCK@", kHalLock);
  body = replace_all(body, "@FF@", kFfComponent);
  body = replace_all(body, "@PLANT@", kPlantComponent);
  return "#!/bin/sh\n" + comment_block(head, "# ") + body;
}

// The script's body; @NAME@ and @UNITS@ are filled in.
const char* const kLearnBody = R"SH(set -eu
cd "$(dirname "$0")"
fail() { echo "learn.sh: $*" >&2; exit 1; }
[ $# -ge 2 ] || fail "usage: sh learn.sh K CONFIG [--reset]"
K=$1
cfg=$2
reset=${3:-}
case "$K" in ''|*[!0-9]*) fail "K = '$K': expected a number of trials" ;; esac
pdilc=${PDILC:-pdilc}
command -v "$pdilc" >/dev/null 2>&1 || fail "$pdilc not found (set PDILC to the pdilc program)"
mkdir -p learn
j=1
while [ "$j" -le "$K" ]; do
  # The table of this trial: CONFIG's, exported and compiled into the component.
  rm -rf "learn/export_$j"
  "$pdilc" export "$cfg" --format linuxcnc --out "learn/export_$j" --name @NAME@     --machine-units @UNITS@ >/dev/null
  cp "learn/export_$j/pdilc_ff.comp" ../pdilc_ff.comp
  sh run.sh $reset >/dev/null
  cp hal_record.txt "learn/trial_$j.txt"
  rc=0
  "$pdilc" learn "$cfg" --trial "learn/trial_$j.txt" --out "learn/config_$j.toml"     --machine-units @UNITS@ || rc=$?
  [ "$rc" = 0 ] || fail "trial $j: pdilc learn exited with $rc; stopped (learn/learning_log.csv)"
  cfg="learn/config_$j.toml"
  j=$((j + 1))
done
echo "learn.sh: $K trials; the learning curve: $pdilc learn --log sim/learn/learning_log.csv"
)SH";

std::string learn_sh(const ExportedController& c, const std::string& name) {
  std::vector<std::string> head =
      export_preamble(c, "learning trial after trial in LinuxCNC's HAL");
  head.push_back("");
  head.push_back("Usage: PDILC=/path/to/pdilc sh learn.sh K CONFIG [--reset]");
  head.push_back("K trials of the simulated stage, each with the tables of the config before it:");
  head.push_back("trial j exports config j-1 (CONFIG for j = 1) into learn/export_j, puts its");
  head.push_back("pdilc_ff.comp beside this folder, runs run.sh (one HAL trial, a fresh session),");
  head.push_back("keeps its record as learn/trial_j.txt, and `pdilc learn` makes");
  head.push_back("learn/config_j.toml from it; the learning log is learn/learning_log.csv.");
  head.push_back(
      "A refused update (exit status 5) stops the loop. Each trial is a new HAL session");
  head.push_back("with the component compiled again: the tables are constant data of pdilc_ff.");
  std::string body = kLearnBody;
  body = replace_all(body, "@NAME@", name);
  body = replace_all(body, "@UNITS@", c.position_unit());
  return "#!/bin/sh\n" + comment_block(head, "# ") + body;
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
  files.push_back({sim(kTrialHal), "LinuxCNC HAL file: one trial of the closed-loop check",
                   trial_hal(c, name, tr.size())});
  files.push_back(
      {sim("record.sh"), "shell script: halsampler records the trial", record_sh(c, tr.size())});
  files.push_back({sim(kRunScript), "shell script: the closed-loop check in halrun",
                   run_sh(c, name, tr.size()), true});
  files.push_back({sim("learn.sh"),
                   "shell script: K learning trials in halrun, pdilc learn between",
                   learn_sh(c, name), true});
  return files;
}

}  // namespace pdilc
