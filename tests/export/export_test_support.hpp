#pragma once
// Tuned configs for the export tests, made the way `pdilc tune` makes them: a real (short)
// learning run of the paper's stage on the triangle, turned into a TunedConfig by
// make_tuned_config(); the certificate numbers are filled by hand.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <tuple>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/learning/learning_setup.hpp"
#include "pdilc/learning/trial.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/tuned_config.hpp"
#include "tests/test_trajectories.hpp"

namespace pdilc::test {

// Every file under `dir` (relative paths); empty when `dir` does not exist.
inline std::set<std::string> files_in(const std::string& dir) {
  namespace fs = std::filesystem;
  std::set<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    out.insert(fs::relative(e.path(), dir).string());
  return out;
}

// s in single quotes, for a shell command line.
inline std::string q(const std::string& s) { return "'" + s + "'"; }

// A short learning run and its tuned config: the run keeps the last trial, whose applied learned
// signals (run.last.x.l, run.last.y.l) are the simulator's feedforward that exports must
// reproduce.
struct LearnedCase {
  Trajectory trajectory;
  LearningSetup setup;
  LearningRun run;
  TunedConfig config;
};

// PDILC with `index` (commanded: the sample grid; measured: the uniform grid) and `ends` (time:
// the hybrid table; pinned: the paper-literal one).
inline LearnedCase make_learned_case(ControllerKind kind, Architecture arch, int iterations = 3,
                                     PdilcIndex index = PdilcIndex::commanded,
                                     PdilcEnds ends = PdilcEnds::time) {
  LearnedCase lc;
  const Stage stage = builtin_paper_stage();
  lc.trajectory = make_trajectory("triangle", stage.ts_s);
  LearningSettings s;
  s.controller = kind;
  s.architecture = arch;
  s.iterations = iterations;
  s.index = index;
  s.ends = ends;
  if (arch == Architecture::serial) s.q = QFilterSpec::parse("forget:0.99");
  lc.setup = resolve_learning(stage, lc.trajectory, s);
  const TrialRunner runner(stage, lc.trajectory, Integrator::exact);
  RunOptions ro;
  ro.contour_each_iteration = false;
  ro.keep_first_trial = false;
  lc.run = run_learning(runner, lc.setup, ro);
  TunedConfig& c = lc.config;
  c = make_tuned_config(stage, lc.trajectory, s, lc.setup, lc.run);
  c.created = "2024-01-02T03:04:05Z";  // fixed: the export copies the config's own time stamp
  c.notes = "export test config";
  c.baseline_rms_contour = lc.run.history.front().rms_contour;
  c.certificate[0] = {0.7, 0.93, 0.98};
  c.certificate[1] = {0.8, 0.96, 0.99};
  return lc;
}

// The learning runs are the slow part: one per (kind, architecture, index, ends) per process.
inline const LearnedCase& learned_case(ControllerKind kind, Architecture arch,
                                       PdilcIndex index = PdilcIndex::commanded,
                                       PdilcEnds ends = PdilcEnds::time) {
  static std::map<std::tuple<int, int, int, int>, LearnedCase> cache;
  const auto key = std::make_tuple(static_cast<int>(kind), static_cast<int>(arch),
                                   static_cast<int>(index), static_cast<int>(ends));
  auto it = cache.find(key);
  if (it == cache.end())
    it = cache.emplace(key, make_learned_case(kind, arch, 3, index, ends)).first;
  return it->second;
}

inline const TunedConfig& learned_config(ControllerKind kind, Architecture arch,
                                         PdilcIndex index = PdilcIndex::commanded,
                                         PdilcEnds ends = PdilcEnds::time) {
  return learned_case(kind, arch, index, ends).config;
}

// The demo's tuned PDILC config as the README reports it (`pdilc demo`, section 3: contour RMS
// 0.184 µm): the stage the demo identified from the bundled logs and the gains, Q filter and grid
// its tune found, copied from that run's tune/tuned.toml with every digit; the tables are learned
// again here (100 iterations, as the tune does), which gives that file's tables and results. (The
// demo's tune has a time budget: on a loaded machine it stops earlier, at another point.)
inline TunedConfig make_demo_tuned_config() {
  Stage stage = builtin_paper_stage();
  stage.name = "identified";
  stage.description = "plants identified from plants/logs/paper_{x,y}_step.csv (the demo)";
  stage.x.plant = {{-0.13956841578498705, 5.2967427640096938},
                   {1.0, 5.8048400313452779, 5.5689024604929438}};
  stage.y.plant = {{-0.061718334995928478, 2.1322181032879355},
                   {1.0, 2.7590645203011563, 2.127113395564499}};
  stage.x.feedback = {4.3949439585782262, 3.139707782650011, 0.88265039054073813};
  stage.y.feedback = {3.7618324571875204, 2.7923814653967574, 4.9968080284601015};
  stage.x.learning = {0.19166000032305908, 0.10000000000000001, 0.002051982989846296};
  stage.y.learning = {1.282627525139572, 0.050000000000000003, 0.014109476691066422};
  const Trajectory tr = make_trajectory("triangle", stage.ts_s);
  LearningSettings s;
  s.controller = ControllerKind::pdilc;
  s.architecture = Architecture::parallel;
  s.q = QFilterSpec::parse("lowpass:2:1.427964473892712");
  s.lead = 1;
  s.iterations = 100;
  s.dx_um = 0.030160000000023501;
  // The demo's tune of that run: the paper-literal table at the measured master position.
  s.ends = PdilcEnds::pinned;
  s.index = PdilcIndex::measured;
  const LearningSetup setup = resolve_learning(stage, tr, s);
  const TrialRunner runner(stage, tr, Integrator::exact);
  RunOptions ro;
  ro.contour_each_iteration = false;
  ro.keep_first_trial = false;
  const LearningRun run = run_learning(runner, setup, ro);
  TunedConfig c = make_tuned_config(stage, tr, s, setup, run);
  c.created = "2024-01-02T03:04:05Z";
  c.notes = "the demo's tuned config, learned again";
  c.baseline_rms_contour = 3.0518773992286423;  // the paper's gains (demo report)
  c.certificate[0] = {0.9811286565515801, 0.98994479976457461, 1.0000000000007259};
  c.certificate[1] = {0.97483481085930834, 0.98975513358018663, 1.0000000000008684};
  return c;
}

inline const TunedConfig& demo_tuned_config() {
  static const TunedConfig c = make_demo_tuned_config();
  return c;
}

// The short triangle written to `csv` at full precision and read back from it (a config names
// its trajectory's file, so that an export can rebuild it).
inline Trajectory write_short_triangle_csv(const std::string& csv, const Stage& stage) {
  const Trajectory tri = short_triangle(stage);
  std::string text = "t,x,y\n";
  char buf[96];
  for (std::size_t k = 0; k < tri.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g\n", tri.t[k], tri.x[k], tri.y[k]);
    text += buf;
  }
  write_file_atomic(csv, text);
  return make_trajectory(csv, stage.ts_s);
}

// A config of 30 learning trials of `s` on the short triangle read from a CSV file (so that a
// HAL trial takes under two seconds); `csv` is where the trajectory is written (the config
// names that path).
inline TunedConfig make_short_config(const std::string& csv, const Stage& stage,
                                     const LearningSettings& s, const std::string& notes) {
  const Trajectory tr = write_short_triangle_csv(csv, stage);
  const LearningSetup setup = resolve_learning(stage, tr, s);
  const TrialRunner runner(stage, tr, Integrator::exact);
  const LearningRun run = run_learning(runner, setup);
  TunedConfig c = make_tuned_config(stage, tr, s, setup, run);
  c.created = "2024-01-02T03:04:05Z";
  c.notes = notes;
  c.baseline_rms_contour = run.history.front().rms_contour;
  c.certificate[0] = {0.9, 0.95, 0.97};
  c.certificate[1] = {0.9, 0.95, 0.97};
  return c;
}

inline LearningSettings short_config_settings(ControllerKind k, Architecture arch) {
  LearningSettings s;
  s.controller = k;
  s.architecture = arch;
  s.q = QFilterSpec::parse("forget:0.99");
  s.iterations = 30;
  return s;
}

// TDILC, serial architecture, and a one-sample input delay on y: the paths the demo's config
// does not take.
inline TunedConfig make_short_tdilc_config(const std::string& csv) {
  Stage stage = builtin_paper_stage();
  stage.y.delay_samples = 1;
  return make_short_config(csv, stage,
                           short_config_settings(ControllerKind::tdilc, Architecture::serial),
                           "short TDILC test config");
}

// PDILC (parallel) with its rests in time, on the sample grid (index commanded) or on the
// uniform grid (index measured).
inline TunedConfig make_short_pdilc_config(const std::string& csv, PdilcIndex index) {
  LearningSettings s = short_config_settings(ControllerKind::pdilc, Architecture::parallel);
  s.index = index;
  return make_short_config(csv, builtin_paper_stage(), s, "short PDILC test config");
}

// A scratch directory under the build tree, unique to this process (ctest -j runs test cases
// side by side), emptied first. Each name belongs to one test case, so the directories of
// earlier runs of that name are removed as well.
inline std::string export_scratch(const std::string& name) {
  const std::string base = std::string(PDILC_BINARY_DIR) + "/test_scratch/export_" + name;
  const std::string dir = base + "_" + std::to_string(::getpid());
  const int rc = std::system(("rm -rf '" + base + "'_[0-9]* && mkdir -p '" + dir + "'").c_str());
  (void)rc;
  return dir;
}

}  // namespace pdilc::test
