#pragma once
// The names the LinuxCNC files of one export share (docs/export.md, "LinuxCNC"): the two HAL
// components, their HAL instances, the signals the exported HAL file connects to, and the files
// of the closed-loop check in the sim/ folder. Kept in one place so that the HAL file, the check's
// HAL file and the check itself cannot disagree.
#include <cstddef>
#include <string>

namespace pdilc::linuxcnc {

// halcompile sources: a component's name is its file name (pdilc_ff.comp, loadrt pdilc_ff).
inline constexpr const char* kFfComponent = "pdilc_ff";
inline constexpr const char* kPlantComponent = "pdilc_plant";

// The closed-loop check, in the folder sim/ beside the HAL file.
inline constexpr const char* kSimDir = "sim";
inline constexpr const char* kSessionHal = "session.hal";       // the HAL session, thread started
inline constexpr const char* kTrialHal = "trial.hal";           // one trial (the check)
inline constexpr const char* kLearnHal = "learn.hal";           // K learning trials
inline constexpr const char* kTrialScript = "trial.sh";         // one trial inside the session
inline constexpr const char* kLearnTrials = "learn_trials.sh";  // the loop inside the session
inline constexpr const char* kLearnScript = "learn.sh";
inline constexpr const char* kRunScript = "run.sh";
// The simulated stage's HAL instance; it also sequences the trials (its pin start).
inline constexpr const char* kPlantInstance = "pdilc-plant";
inline constexpr const char* kReferenceStream = "reference.stream";
inline constexpr const char* kRecord = "hal_record.txt";
// halsampler prints floats with %f (6 decimals): the check records every value times 2^100 (an
// exact scaling), so that the printed decimal reads back as the very double HAL computed for
// every magnitude above 1e-20 (below, the absolute error is under 2^-100).
inline constexpr int kRecordScaleExponent = 100;
// HAL sessions share one global shared memory: pdilc's tests and checks take this lock (flock)
// around each session.
inline constexpr const char* kHalLock = "/tmp/pdilc_halrun_test.lock";

// The userspace loader of pdilc_ff's tables (halcompile --userspace source pdilc_ff_load.c), run
// as `loadusr -w pdilc_ff_load NAME-ff FILE`: it reads a table file (PREFIX.table) and hands it
// to the component kLoadBlock entries per axis per servo period through HAL pins.
inline constexpr const char* kLoader = "pdilc_ff_load";
inline constexpr int kLoadBlock = 32;
// The table file's first line (then "layout 0xHHHHHHHH", "entries N", N lines "x y", "end").
inline constexpr const char* kTableMagic = "pdilc-ff-table 1";
inline std::string table_file(const std::string& name) { return name + ".table"; }

// The most entries a table of pdilc_ff.comp may have. Its two tables per axis (the active one
// and the one loaded for the next trial) live in HAL's shared memory (hal_malloc), which
// LinuxCNC 2.9 sizes at 1 MiB for every component, pin and signal of the machine: 32 bytes per
// entry (2 buffers x 2 axes x 8 bytes), so 16384 entries take half of it. That is 16 s of
// samples at 1 kHz, longer than a learning trial.
inline constexpr std::size_t kMaxComponentTable = 16384;

// HAL instance of pdilc_ff (loadrt pdilc_ff names=NAME-ff) and the sum2 instances that add its
// outputs (NAME-ff-x, NAME-ff-y).
inline std::string ff_instance(const std::string& name) { return name + "-ff"; }
inline std::string ff_sum(const std::string& name, const std::string& axis) {
  return name + "-ff-" + axis;
}
// The signals the exported HAL file connects to and the machine's HAL provides, per axis "x" or
// "y": AXIS-pos-cmd (joint.N.motor-pos-cmd), AXIS-pos-fb (the encoder position, also
// joint.N.motor-pos-fb), AXIS-enable (joint.N.amp-enable-out), AXIS-output (to the DAC or PWM);
// and NAME-ff-enable, which switches the learned feedforward on.
inline std::string axis_signal(const std::string& axis, const char* what) {
  return axis + "-" + what;
}
inline std::string ff_enable_signal(const std::string& name) { return name + "-ff-enable"; }

}  // namespace pdilc::linuxcnc
