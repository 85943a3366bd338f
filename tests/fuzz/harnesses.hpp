#pragma once
// The fuzz harnesses: one function per reader of untrusted input, shared by the libFuzzer
// programs (tests/fuzz/fuzz_*.cpp, built with clang by `scripts/run fuzz`) and by the replay of
// every input that ever crashed one (tests/fuzz/crashers_replay_test.cpp, in the release suite).
//
// A harness feeds the bytes to the reader. Bad input must end in pdilc::Error with a message
// of one line; anything else (a sanitizer report, another exception, a second line) is a
// crash. Where a reader accepts the input, what pdilc writes from it must read back the same
// (stage files and tuned configs: the one TOML writer and the strict reader agree).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "pdilc/base/error.hpp"
#include "pdilc/geometry/trajectory.hpp"
#include "pdilc/identification/axis_file.hpp"
#include "pdilc/identification/io_log.hpp"
#include "pdilc/io/toml_fields.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/tune_scenario.hpp"
#include "pdilc/tuning/tuned_config.hpp"

namespace pdilc::fuzz {

// Stops the process the way a sanitizer would: the fuzzer keeps the input, a test fails.
[[noreturn]] inline void crash(const std::string& why) {
  std::fprintf(stderr, "fuzz harness: %s\n", why.c_str());
  std::abort();
}

// Runs `read`; a pdilc::Error is the expected answer to bad input, with a message on one line.
inline void expect_clean(const std::function<void()>& read) {
  try {
    read();
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.empty() || what.find('\n') != std::string::npos)
      crash("a bad-input message is not one line: " + what);
  }
}

// Readers that take a path get the bytes through a file of this process (identification's log
// and axis readers read files only).
inline std::string input_file(const std::uint8_t* data, std::size_t size, const char* name) {
  const std::string path = "/tmp/pdilc-fuzz-" + std::to_string(::getpid()) + "-" + name;
  std::ofstream os(path, std::ios::binary | std::ios::trunc);
  os.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

inline bool same_axis(const AxisModel& a, const AxisModel& b) {
  return a.plant.num == b.plant.num && a.plant.den == b.plant.den &&
         a.delay_samples == b.delay_samples && a.u_limit == b.u_limit && a.feedback == b.feedback &&
         a.learning == b.learning && a.friction.coulomb == b.friction.coulomb &&
         a.friction.viscous == b.friction.viscous &&
         a.measurement.noise_um == b.measurement.noise_um &&
         a.measurement.quantization_um == b.measurement.quantization_um;
}

// A trajectory CSV "t,x,y" at Ts = 1 ms (simulate --trajectory).
inline int trajectory_csv(const std::uint8_t* data, std::size_t size) {
  expect_clean([&] { (void)parse_trajectory_csv(text(data, size), "fuzz.csv", 1e-3); });
  return 0;
}

// An identification log (identify LOG.csv): with and without an expected period, and with the
// columns picked by index (--columns 1,2,3).
inline int log_csv(const std::uint8_t* data, std::size_t size) {
  const std::string path = input_file(data, size, "log.csv");
  expect_clean([&] { (void)ident::read_io_log(path); });
  expect_clean([&] { (void)ident::read_io_log(path, 1e-3); });
  expect_clean([&] {
    (void)ident::read_io_log(path, std::nullopt, ident::LogColumns{"1", "2", "3"});
  });
  std::remove(path.c_str());
  return 0;
}

// A stage file (--stage FILE); an accepted one must round-trip through stage_to_toml.
inline int stage_toml(const std::uint8_t* data, std::size_t size) {
  expect_clean([&] {
    const Stage s = parse_stage_toml(text(data, size), "fuzz.toml");
    const Stage r = parse_stage_toml(stage_to_toml(s), "written.toml");
    if (!same_axis(s.x, r.x) || !same_axis(s.y, r.y) || s.ts_s != r.ts_s || s.name != r.name)
      crash("a stage file does not read back as written");
  });
  return 0;
}

// An axis file (--axis-x FILE): a stage axis at the document root, or one written by
// `pdilc identify` (with an [identified] table), read as `pdilc simulate` reads it.
inline int axis_toml(const std::uint8_t* data, std::size_t size) {
  expect_clean([&] {
    const TomlValue doc = parse_toml_text(text(data, size), "fuzz.toml");
    const TomlTable root(doc, "");
    if (!root.has("identified")) {
      const AxisModel a = axis_from_toml(root, 1e-3);
      a.validate("axis");
      return;
    }
    const std::string path = input_file(data, size, "axis.toml");
    struct Remove {
      std::string p;
      ~Remove() { std::remove(p.c_str()); }
    } remove{path};
    (void)ident::load_identified_axis(path);
  });
  return 0;
}

// A tuned config (export CONFIG, simulate --config); an accepted one must round-trip.
inline int tuned_config(const std::uint8_t* data, std::size_t size) {
  expect_clean([&] {
    const TunedConfig c = parse_tuned_config(text(data, size), "fuzz.toml");
    const TunedConfig r = parse_tuned_config(tuned_config_to_toml(c), "written.toml");
    if (r.feedforward[0] != c.feedforward[0] || r.feedforward[1] != c.feedforward[1] ||
        r.learning.iterations != c.learning.iterations || r.learning.lead != c.learning.lead ||
        !same_axis(r.stage.x, c.stage.x) || !same_axis(r.stage.y, c.stage.y))
      crash("a tuned config does not read back as written");
  });
  return 0;
}

// A tune scenario (tune --scenario FILE), with the command line's precedence on some keys.
inline int tune_scenario(const std::uint8_t* data, std::size_t size) {
  expect_clean([&] {
    TuneScenario s;
    apply_tune_scenario(text(data, size), "fuzz.toml", s);
    (void)s.resolved_settings();
  });
  expect_clean([&] {
    TuneScenario s;
    apply_tune_scenario(text(data, size), "fuzz.toml", s,
                        [](const std::string& key) { return key.size() % 2 == 0; });
  });
  return 0;
}

struct Harness {
  const char* name;
  int (*run)(const std::uint8_t*, std::size_t);
};

inline const std::vector<Harness>& harnesses() {
  static const std::vector<Harness> all{
      {"trajectory_csv", trajectory_csv}, {"log_csv", log_csv},
      {"stage_toml", stage_toml},         {"axis_toml", axis_toml},
      {"tuned_config", tuned_config},     {"tune_scenario", tune_scenario}};
  return all;
}

}  // namespace pdilc::fuzz
