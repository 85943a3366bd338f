// LinuxCNC integration: the exported INI fragment and HAL file, with the exported component
// pdilc_ff compiled and installed, are loaded into LinuxCNC's own halrun (Debian packages
// linuxcnc-uspace, linuxcnc-uspace-dev); every gain pin is read back and compared with the
// config in machine units, the feedforward's wiring and the order of the functions in the servo
// thread are checked, and the exported pid runs a command sequence whose output must be pdilc's
// PID. halrun is stopped afterwards (halrun -U) even when a check fails, so that no rtapi process
// lingers.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/export/export_files.hpp"
#include "pdilc/sim/loop.hpp"
#include "tests/export/export_test_support.hpp"
#include "tests/export/hal_test_support.hpp"

using namespace pdilc;
using namespace pdilc::test;
using Catch::Contains;

namespace {

// "show pin" lines: Owner Type Dir Value Name [<== | ==> signal]; name -> value text.
std::map<std::string, std::string> parse_pins(const std::string& text) {
  std::map<std::string, std::string> pins;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) {
    std::istringstream ls(line);
    std::string owner, type, dir, value, name;
    if (!(ls >> owner >> type >> dir >> value >> name)) continue;
    if (owner.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string rest, sig;
    if (ls >> rest >> sig) value += " " + rest + " " + sig;  // keep the linked signal
    pins[name] = value;
  }
  return pins;
}

// A tiny reader for the INI fragment: [SECTION] KEY = VALUE (comment lines start with #).
std::map<std::string, std::string> parse_ini(const std::string& text) {
  std::map<std::string, std::string> out;
  std::istringstream is(text);
  std::string line, section;
  while (std::getline(is, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] == '[') {
      section = line.substr(1, line.find(']') - 1);
      continue;
    }
    const auto eq = line.find(" = ");
    REQUIRE(eq != std::string::npos);
    out[section + "." + line.substr(0, eq)] = line.substr(eq + 3);
  }
  return out;
}

double pin_value(const std::map<std::string, std::string>& pins, const std::string& name) {
  const auto it = pins.find(name);
  INFO("pin " << name);
  REQUIRE(it != pins.end());
  return std::strtod(it->second.c_str(), nullptr);
}

// "show thread" lines "  N function-name": function -> position in the thread.
std::map<std::string, int> thread_functions(const std::string& text) {
  std::map<std::string, int> out;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) {
    std::istringstream ls(line);
    int n = 0;
    std::string f, rest;
    if ((ls >> n >> f) && !(ls >> rest)) out[f] = n;
  }
  return out;
}

void check_session(const TunedConfig& c, const std::string& label) {
  INFO(label);
  char tmpl[] = "/tmp/pdilc_halrun_XXXXXX";
  REQUIRE(::mkdtemp(tmpl) != nullptr);
  const std::string dir = tmpl;
  const std::string name = "tuned";
  ExportOptions o;
  o.formats = {ExportFormat::linuxcnc};
  o.out_dir = dir;
  o.name = name;
  o.units = MachineUnits::mm;
  write_export(render_export(c, "tuned.toml", o), dir);
  const ExportedController x = make_exported_controller(c, MachineUnits::mm, "tuned.toml");

  // The INI holds the exact numbers (shortest round-trip decimals).
  const auto ini = parse_ini(read_file(dir + "/" + name + ".ini"));
  CHECK(ini.at("EMCMOT.SERVO_PERIOD") == std::to_string(x.servo_period_ns));
  for (const ExportedAxis& a : x.axis) {
    const std::string j = "JOINT_" + std::to_string(a.joint) + ".";
    CHECK(std::strtod(ini.at(j + "P").c_str(), nullptr) == a.feedback.kp);
    CHECK(std::strtod(ini.at(j + "I").c_str(), nullptr) == a.feedback.ki);
    CHECK(std::strtod(ini.at(j + "D").c_str(), nullptr) == a.feedback.kd);
    CHECK(ini.count(j + "MAX_OUTPUT") == (a.u_limit ? 1u : 0u));
    if (a.u_limit) CHECK(std::strtod(ini.at(j + "MAX_OUTPUT").c_str(), nullptr) == *a.u_limit);
  }

  std::ostringstream wrapper;
  // LinuxCNC's motion module would create servo-thread at [EMCMOT]SERVO_PERIOD; headless halrun
  // gets it from the threads component (a POSIX thread, non-realtime as nobody).
  wrapper << "loadrt threads name1=servo-thread period1=" << x.servo_period_ns << "\n"
          << "source " << name << ".hal\n"
          << "show pin pid.\nshow pin " << name << "-ff\nshow thread servo-thread\n";
  write_file_atomic(dir + "/wrapper.hal", wrapper.str());

  std::map<std::string, std::string> pins;
  std::string out;
  {
    HalLock lock;
    InstalledComponent ff(dir + "/pdilc_ff.comp", dir);
    HalSession hal(dir);
    const int rc = hal.run(name + ".ini", "wrapper.hal");
    out = read_file(dir + "/halrun.out");
    INFO("halrun exit " << rc << "\nstdout:\n"
                        << out << "\nstderr:\n"
                        << read_file(dir + "/halrun.err"));
    REQUIRE(rc == 0);
    pins = parse_pins(out);
  }  // halrun -U, the component uninstalled
  const bool par = x.architecture == Architecture::parallel;
  for (const ExportedAxis& a : x.axis) {
    const std::string p = "pid." + std::to_string(a.joint) + ".";
    INFO("axis " << a.name);
    // halcmd prints 7 significant digits.
    CHECK(pin_value(pins, p + "Pgain") == Approx(a.feedback.kp).epsilon(1e-6));
    CHECK(pin_value(pins, p + "Igain") == Approx(a.feedback.ki).epsilon(1e-6));
    CHECK(pin_value(pins, p + "Dgain") == Approx(a.feedback.kd).epsilon(1e-6));
    for (const char* zero : {"FF0", "FF1", "FF2", "bias", "deadband"})
      CHECK(pin_value(pins, p + zero) == 0.0);
    CHECK(pin_value(pins, p + "maxoutput") == Approx(a.u_limit ? *a.u_limit : 0.0).epsilon(1e-6));
    CHECK(pins.at(p + "error-previous-target") == "FALSE");
    // The wiring: the machine's signals, the feedforward into the sum, the sum's place.
    const std::string sum = name + "-ff-" + a.name;
    CHECK_THAT(pins.at(p + "feedback"), Contains("<== " + a.name + "-pos-fb"));
    CHECK_THAT(pins.at(p + "enable"), Contains("<== " + a.name + "-enable"));
    CHECK_THAT(pins.at(name + "-ff.out-" + a.name), Contains("==> " + name + "-" + a.name + "-ff"));
    CHECK_THAT(pins.at(sum + ".in1"), Contains("<== " + name + "-" + a.name + "-ff"));
    if (par) {
      CHECK_THAT(pins.at(p + "command"), Contains("<== " + a.name + "-pos-cmd"));
      CHECK_THAT(pins.at(sum + ".in0"), Contains("<== " + name + "-" + a.name + "-pid-out"));
      CHECK_THAT(pins.at(sum + ".out"), Contains("==> " + a.name + "-output"));
    } else {
      CHECK_THAT(pins.at(sum + ".in0"), Contains("<== " + a.name + "-pos-cmd"));
      CHECK_THAT(pins.at(p + "command"), Contains("<== " + name + "-" + a.name + "-cmd-ff"));
      CHECK_THAT(pins.at(p + "output"), Contains("==> " + a.name + "-output"));
    }
  }
  CHECK_THAT(pins.at(name + "-ff.enable"), Contains("<== " + name + "-ff-enable"));
  if (x.position_indexed()) {
    CHECK_THAT(pins.at(name + "-ff.master-cmd"), Contains("<== x-pos-cmd"));
    // The measured master position only where the slave looks its table up there.
    if (x.index == PdilcIndex::measured)
      CHECK_THAT(pins.at(name + "-ff.master-pos"), Contains("<== x-pos-fb"));
    else
      CHECK(pins.count(name + "-ff.master-pos") == 0);
    for (const char* pin : {"-ff.sample", "-ff.left-start", "-ff.arrived"})
      CHECK(pins.count(name + pin) == 1);
  } else {
    CHECK(pins.count(name + "-ff.sample") == 1);
  }
  // The thread order: the feedforward before the pid; the sums after the pid (parallel: they
  // add to its output) or before it (serial: they make its command).
  const auto order = thread_functions(out);
  const auto at = [&](const std::string& f) {
    INFO("function " << f << " in servo-thread");
    REQUIRE(order.count(f) == 1);
    return order.at(f);
  };
  CHECK(at(name + "-ff") < at("pid.0.do-pid-calcs"));
  if (par)
    CHECK(at("pid.1.do-pid-calcs") < at(name + "-ff-x"));
  else
    CHECK(at(name + "-ff-y") < at("pid.0.do-pid-calcs"));
  // No realtime process lingers after halrun -U.
  int live = live_rtapi_processes();
  for (int i = 0; i < 30 && live > 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    live = live_rtapi_processes();
  }
  CHECK(live == 0);
  const int rc = std::system(("rm -rf '" + dir + "'").c_str());
  (void)rc;
}

// LinuxCNC's pid, loaded from the exported files, runs N servo periods on a command/feedback
// sequence [mm] played by streamer (before the pid functions) and recorded by sampler (after
// them): its output must be pdilc's PID (loop.hpp, native gains per um) on the same error in um.
void check_pid_output(const TunedConfig& c) {
  char tmpl[] = "/tmp/pdilc_halrun_XXXXXX";
  REQUIRE(::mkdtemp(tmpl) != nullptr);
  const std::string dir = tmpl;
  ExportOptions o;
  o.formats = {ExportFormat::linuxcnc};
  o.out_dir = dir;
  o.name = "tuned";
  write_export(render_export(c, "tuned.toml", o), dir);
  const ExportedController x = make_exported_controller(c, MachineUnits::mm, "tuned.toml");
  const std::size_t n = 300;
  std::vector<double> cmd[2], fb[2];
  std::ostringstream stream;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k);
    cmd[0].push_back(0.05 * std::sin(0.1 * t) + 1e-4 * t);  // [mm]
    fb[0].push_back(0.02 * std::cos(0.07 * t));
    cmd[1].push_back(-0.03 * std::sin(0.05 * t + 0.3));
    fb[1].push_back(0.01 * std::sin(0.21 * t) - 2e-5 * t);
    stream << exact_c_double(cmd[0][k], "cmd") << " " << exact_c_double(fb[0][k], "fb") << " "
           << exact_c_double(cmd[1][k], "cmd") << " " << exact_c_double(fb[1][k], "fb") << "\n";
  }
  write_file_atomic(dir + "/pid_in.stream", stream.str());
  // halcmd passes quoted arguments on with their quotes: the shell commands live in scripts.
  write_file_atomic(dir + "/wait_empty.sh",
                    "for i in $(seq 200); do\n"
                    "  [ \"$(halcmd -s getp streamer.0.curr-depth)\" = 0 ] && exit 0\n"
                    "  sleep 0.05\n"
                    "done\nexit 1\n");
  write_file_atomic(dir + "/sample.sh",
                    "halsampler -t -n " + std::to_string(n) + " > pid_out.txt\n");
  std::ostringstream w;
  // The exported HAL file's own signals carry the sequence (the feedforward stays off: its
  // enable signal is never set).
  w << "loadrt threads name1=servo-thread period1=" << x.servo_period_ns << "\n"
    << "loadrt streamer depth=" << n + 1 << " cfg=ffff\n"
    << "addf streamer.0 servo-thread\n"  // first: the inputs of period k before pid runs
    << "source tuned.hal\n"
    << "loadrt sampler depth=" << 8 * n << " cfg=ff\n"
    << "addf sampler.0 servo-thread\n"  // last: the outputs of period k
    << "sets x-enable 1\nsets y-enable 1\n"
    << "net x-pos-cmd streamer.0.pin.0\nnet x-pos-fb streamer.0.pin.1\n"
    << "net y-pos-cmd streamer.0.pin.2\nnet y-pos-fb streamer.0.pin.3\n"
    << "net tuned-x-pid-out => sampler.0.pin.0\nnet tuned-y-pid-out => sampler.0.pin.1\n"
    << "loadusr -w halstreamer pid_in.stream\n"
    << "start\nloadusr -w sh wait_empty.sh\nstop\n"
    << "loadusr -w sh sample.sh\n";
  write_file_atomic(dir + "/wrapper.hal", w.str());
  {
    HalLock lock;
    InstalledComponent ff(dir + "/pdilc_ff.comp", dir);
    HalSession hal(dir);
    const int rc = hal.run("tuned.ini", "wrapper.hal");
    INFO("halrun exit " << rc << "\nstdout:\n"
                        << read_file(dir + "/halrun.out") << "\nstderr:\n"
                        << read_file(dir + "/halrun.err"));
    REQUIRE(rc == 0);
  }
  // halsampler -t: "k u_x u_y" per period (%f: 6 decimals).
  std::istringstream is(read_file(dir + "/pid_out.txt"));
  std::vector<double> got[2];
  long k_read = 0;
  double ux = 0, uy = 0;
  std::size_t rows = 0, misnumbered = 0;
  while (is >> k_read >> ux >> uy) {
    if (k_read != static_cast<long>(rows)) ++misnumbered;
    got[0].push_back(ux), got[1].push_back(uy);
    ++rows;
  }
  REQUIRE(rows == n);
  CHECK(misnumbered == 0);
  for (int a = 0; a < 2; ++a) {
    INFO("axis " << a);
    // pdilc's PID on e [um] with the config's own gains (loop.hpp's coefficients).
    const PidCoefficients pc = PidCoefficients::from(c.stage.axis(a).feedback, c.stage.ts_s);
    double sum = 0.0, e_prev = 0.0, worst = 0.0;
    std::size_t bad = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double e_um = (cmd[a][k] - fb[a][k]) * 1000.0;
      sum += e_um;
      const double u = pc.ce * e_um + pc.cs * sum + pc.cp * e_prev;
      e_prev = e_um;
      const double diff = std::abs(got[a][k] - u);
      worst = std::max(worst, diff);
      // halsampler's %f rounds to 1e-6; both sides' arithmetic differs by a few ulps.
      if (diff > 1e-6 + 1e-10 * std::abs(u)) ++bad;
    }
    INFO("largest difference " << worst);
    CHECK(bad == 0);
  }
  const int rc = std::system(("rm -rf '" + dir + "'").c_str());
  (void)rc;
}

}  // namespace

TEST_CASE("LinuxCNC halrun loads the exported INI and HAL files and reads the gains back",
          "[export][linuxcnc][halrun]") {
  require_linuxcnc();
  // One test case, sessions one after the other (HAL state is global).
  TunedConfig tdilc = test::learned_config(ControllerKind::tdilc, Architecture::parallel);
  tdilc.stage.y.u_limit = 7.5;  // MAX_OUTPUT where the stage has an actuator limit
  check_session(tdilc, "TDILC, parallel, y limited to 7.5");
  check_session(test::learned_config(ControllerKind::tdilc, Architecture::serial), "TDILC, serial");
  check_session(test::learned_config(ControllerKind::pdilc, Architecture::parallel),
                "PDILC, parallel, index commanded");
  check_session(
      test::learned_config(ControllerKind::pdilc, Architecture::serial, PdilcIndex::measured),
      "PDILC, serial, index measured");
  // The exported gains in LinuxCNC's pid give pdilc's PID output, period by period.
  check_pid_output(test::learned_config(ControllerKind::pdilc, Architecture::parallel));
}
