#include "pdilc/export/linuxcnc_sim_scripts.hpp"

#include <cmath>

#include "pdilc/export/export_header_text.hpp"
#include "pdilc/export/linuxcnc_names.hpp"

namespace pdilc {
namespace {

using namespace linuxcnc;

std::string sim(const std::string& file) { return std::string(kSimDir) + "/" + file; }

// The body of run.sh; @SAMPLES@, @TIMEOUT@, @INI@, @LOCK@, @FF@, @PLANT@, @LOADER@ are filled in.
const char* const kRunBody = R"SH(set -eu
cd "$(dirname "$0")"
samples=@SAMPLES@
timeout_s=@TIMEOUT@
ini=@INI@
lock=@LOCK@
reset=0
hal=trial.hal
while [ $# -gt 0 ]; do
  case "$1" in
    --reset) reset=1 ;;
    --hal|--timeout)
      [ $# -ge 2 ] || { echo "run.sh: $1 needs a value" >&2; exit 2; }
      if [ "$1" = --hal ]; then hal=$2; else timeout_s=$2; fi
      shift ;;
    *) echo "run.sh: unknown option '$1' (expected --reset, --hal FILE, --timeout S)" >&2; exit 2 ;;
  esac
  shift
done
fail() { echo "run.sh: $*" >&2; exit 1; }
for tool in halrun halcmd halsampler halstreamer halcompile make cc flock ipcs timeout; do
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
cp ../@LOADER@.c build/
( cd build && halcompile --compile ../../@FF@.comp && halcompile --compile ../@PLANT@.comp \
  && halcompile --compile --userspace @LOADER@.c ) >build/compile.log 2>&1 \
  || fail "halcompile failed: $(tail -n 1 build/compile.log) (log: sim/build/compile.log)"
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
timeout "$timeout_s" halrun -i "$ini" -f "$hal" >build/halrun.log 2>&1 || rc=$?
[ "$rc" = 0 ] || fail "halrun failed (exit $rc): $(grep -m 1 -E '^(trial.sh|learn.sh|@LOADER@): ' \
build/halrun.log || grep -i -m 1 error build/halrun.log || tail -n 1 build/halrun.log) (log: \
sim/build/halrun.log)"
if [ "$hal" = trial.hal ]; then
  lines=$(wc -l <hal_record.txt)
  [ "$lines" = "$samples" ] || fail "hal_record.txt has $lines lines: expected $samples, one per \
servo period"
  echo "run.sh: recorded $samples servo periods in sim/hal_record.txt"
fi
)SH";

// The body of trial.sh; @SAMPLES@, @PLANT@, @FF@, @LOADER@ are filled in.
const char* const kTrialBody = R"SH(set -eu
fail() { echo "trial.sh: $*" >&2; exit 1; }
[ $# = 2 ] || fail "usage: sh trial.sh TABLE RECORD (inside the HAL session of session.hal)"
samples=@SAMPLES@
plant=@PLANT@
ff=@FF@
get() { halcmd -s getp "$1"; }
build/@LOADER@ "$ff" "$1" >/dev/null || fail "$1 was not loaded: $ff keeps its table"
[ "$(get $ff.table-pending)" = TRUE ] || fail "$ff has no table pending after loading $1"
swapped=$(get $ff.tables-swapped)
trials=$(get $plant.trials)
halstreamer reference.stream || fail "halstreamer could not fill the streamer from reference.stream"
halcmd setp $plant.start 1
# halsampler numbers the samples since loadrt (and says "overrun" when a trial's first one is not
# 0): numbered from the trial's first sample; a real overrun later stays in the record.
halsampler -t -n "$samples" | awk 'NR == 1 && $1 == "overrun" { next }
  $1 != "overrun" { if (!seen) { first = $1; seen = 1 }; $1 = $1 - first } { print }' >"$2"
halcmd setp $plant.start 0
i=0
while [ "$(get $plant.trials)" = "$trials" ]; do
  i=$((i + 1))
  [ "$i" -le 500 ] || fail "the trial did not end after $samples periods"
  sleep 0.01
done
[ "$(get $ff.tables-swapped)" = "$((swapped + 1))" ] || fail "the trial did not play $1"
)SH";

// The body of learn_trials.sh; @NAME@ and @UNITS@ are filled in.
const char* const kLearnTrialsBody = R"SH(set -eu
fail() { echo "learn.sh: $*" >&2; exit 1; }
K=$PDILC_LEARN_K
cfg=$PDILC_LEARN_CONFIG
pdilc=$PDILC
# The table of trial 1: CONFIG's, written by pdilc export; then each pdilc learn writes the next.
"$pdilc" export "$cfg" --format linuxcnc --out learn/export_0 --name @NAME@ \
  --machine-units @UNITS@ >learn/export_0.log 2>&1 \
  || fail "pdilc export of $cfg failed: $(tail -n 1 learn/export_0.log)"
cp learn/export_0/@NAME@.table learn/table_0.table
j=1
while [ "$j" -le "$K" ]; do
  sh trial.sh "learn/table_$((j - 1)).table" "learn/trial_$j.txt"
  rc=0
  "$pdilc" learn "$cfg" --trial "learn/trial_$j.txt" --out "learn/config_$j.toml" \
    --table "learn/table_$j.table" --machine-units @UNITS@ >>learn/learn.out 2>&1 || rc=$?
  [ "$rc" = 0 ] || fail "trial $j: pdilc learn exited with $rc: $(tail -n 1 learn/learn.out); \
stopped (learn/learning_log.csv)"
  cfg="learn/config_$j.toml"
  j=$((j + 1))
done
# The session's own counters: K trials, K tables swapped in, without a restart.
echo "trials $(halcmd -s getp @PLANT@.trials) tables-swapped $(halcmd -s getp @FF@.tables-swapped)" \
  >learn/session.txt
)SH";

// The body of learn.sh; @PER_TRIAL@ is filled in.
const char* const kLearnBody = R"SH(set -eu
here=$(pwd)
cd "$(dirname "$0")"
fail() { echo "learn.sh: $*" >&2; exit 1; }
[ $# -ge 2 ] && [ $# -le 3 ] || fail "usage: sh learn.sh K CONFIG [--reset]"
K=$1
cfg=$2
reset=${3:-}
case "$K" in ''|*[!0-9]*) fail "K = '$K': expected a number of trials" ;; esac
case "$reset" in ''|--reset) ;; *) fail "unknown option '$reset' (expected --reset)" ;; esac
case "$cfg" in /*) ;; *) cfg="$here/$cfg" ;; esac
[ -f "$cfg" ] || fail "$cfg: no such file"
pdilc=${PDILC:-pdilc}
case "$pdilc" in /*|'') ;; */*) pdilc="$here/$pdilc" ;; esac
command -v "$pdilc" >/dev/null 2>&1 || fail "$pdilc not found (set PDILC to the pdilc program)"
rm -rf learn
mkdir learn
PDILC=$pdilc PDILC_LEARN_K=$K PDILC_LEARN_CONFIG=$cfg
export PDILC PDILC_LEARN_K PDILC_LEARN_CONFIG
rc=0
sh run.sh --hal learn.hal --timeout $((60 + K * @PER_TRIAL@)) $reset || rc=$?
[ ! -f learn/learn.out ] || cat learn/learn.out
[ "$rc" = 0 ] || exit "$rc"
echo "learn.sh: $K trials in one HAL session; the learning curve: $pdilc learn --log \
sim/learn/learning_log.csv"
)SH";

std::string script(const std::vector<std::string>& head, std::string body,
                   const std::vector<std::pair<std::string, std::string>>& fill) {
  for (const auto& [from, to] : fill) body = replace_all(body, from, to);
  return "#!/bin/sh\n" + comment_block(head, "# ") + body;
}

}  // namespace

std::vector<ExportedFile> linuxcnc_sim_scripts(const ExportedController& c, const std::string& name,
                                               std::size_t n) {
  const double trial_s = static_cast<double>(n) * c.ts_s;
  const long timeout_s = 60 + static_cast<long>(std::ceil(5.0 * trial_s));
  const long per_trial_s = 30 + static_cast<long>(std::ceil(5.0 * trial_s));
  const std::string periods =
      std::to_string(n) + " servo periods of " + std::to_string(c.servo_period_ns) + " ns";
  std::vector<std::string> run = export_preamble(c, "closed-loop check in LinuxCNC's HAL");
  run.insert(
      run.end(),
      {"", "Usage: sh run.sh [--reset] [--hal FILE] [--timeout S]",
       "Compiles ../" + std::string(kFfComponent) + ".comp, " + kPlantComponent + ".comp and ../" +
           kLoader + ".c with halcompile into build/, installs",
       "the components into LinuxCNC's module directory for the session (root needed, as",
       "for halcompile --install; a copy installed before is put back afterwards), and "
       "runs",
       "FILE (trial.hal: one trial of " + periods + ", the table ../" + table_file(name) + ",",
       "recorded into hal_record.txt) in halrun. `pdilc export CONFIG --out DIR "
       "--check-linuxcnc`",
       "runs this script and compares the record with pdilc's simulation of the same "
       "trial.",
       "HAL must be free: a running session (LinuxCNC, halrun) stops the check; --reset",
       "stops one that a crashed run left behind. Never use --reset on a running machine."});
  std::vector<std::string> trial = export_preamble(c, "one trial in the check's HAL session");
  trial.insert(trial.end(),
               {"", "Usage (inside the session of session.hal): sh trial.sh TABLE RECORD",
                "Loads TABLE into " + ff_instance(name) + " with " + kLoader +
                    " (it waits in the back buffer), fills the",
                "streamer with reference.stream, starts one trial (" + std::string(kPlantInstance) +
                    ".start), records its " + std::to_string(n),
                "periods into RECORD (halsampler -t, the values times 2^" +
                    std::to_string(kRecordScaleExponent) + ") and checks that the trial",
                "played TABLE (" + ff_instance(name) + ".tables-swapped one more)."});
  std::vector<std::string> loop = export_preamble(c, "the learning trials inside HAL");
  loop.insert(loop.end(),
              {"", "Run by learn.hal (learn.sh): K trials in this one HAL session. Trial j",
               "plays learn/table_(j-1).table (CONFIG's, from pdilc export, for j = 1) with",
               "trial.sh into learn/trial_j.txt, and `pdilc learn` makes learn/config_j.toml",
               "and its table file learn/table_j.table from the record. A refused update stops",
               "the loop."});
  std::vector<std::string> learn =
      export_preamble(c, "learning trial after trial in LinuxCNC's HAL");
  learn.insert(
      learn.end(),
      {"", "Usage: PDILC=/path/to/pdilc sh learn.sh K CONFIG [--reset]",
       "K trials of the simulated stage in ONE HAL session (run.sh --hal learn.hal): the",
       "components are compiled once, and between trials `pdilc learn` turns the record of",
       "trial j (learn/trial_j.txt) into learn/config_j.toml, whose table " + std::string(kLoader),
       "loads into " + ff_instance(name) + "'s back buffer for trial j+1: no halcompile and no",
       "restart between trials. The learning log is learn/learning_log.csv (learn/ starts",
       "empty). A refused update (pdilc learn's exit status 5) stops the loop."});
  const std::vector<std::pair<std::string, std::string>> fill = {
      {"@SAMPLES@", std::to_string(n)},
      {"@TIMEOUT@", std::to_string(timeout_s)},
      {"@PER_TRIAL@", std::to_string(per_trial_s)},
      {"@INI@", "../" + name + ".ini"},
      {"@LOCK@", kHalLock},
      {"@LOADER@", kLoader},
      {"@NAME@", name},
      {"@UNITS@", c.position_unit()}};
  auto with = [&](std::vector<std::pair<std::string, std::string>> extra) {
    extra.insert(extra.end(), fill.begin(), fill.end());
    return extra;
  };
  return {
      {sim(kRunScript), "shell script: the closed-loop check in halrun",
       script(run, kRunBody, with({{"@FF@", kFfComponent}, {"@PLANT@", kPlantComponent}})), true},
      {sim(kTrialScript), "shell script: one trial inside the check's HAL session",
       script(trial, kTrialBody, with({{"@FF@", ff_instance(name)}, {"@PLANT@", kPlantInstance}})),
       true},
      {sim(kLearnTrials), "shell script: the learning trials inside the HAL session",
       script(loop, kLearnTrialsBody,
              with({{"@FF@", ff_instance(name)}, {"@PLANT@", kPlantInstance}})),
       true},
      {sim(kLearnScript), "shell script: K learning trials in one halrun, pdilc learn between",
       script(learn, kLearnBody, fill), true},
  };
}

}  // namespace pdilc
