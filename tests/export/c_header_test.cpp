// The exported C header, compiled by gcc (-std=c99 -Wall -Wextra -Werror -pedantic) and g++ and
// run: its lookup functions reproduce the simulator's feedforward exactly (identical doubles,
// printed with %.17g), both the learned signal the simulator applied in the tuned run's last
// trial and lookup_position_table at positions inside cells, on nodes, below and above the grid.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/compare/time_scaling.hpp"
#include "pdilc/export/export_files.hpp"
#include "pdilc/sim/position_grid.hpp"
#include "tests/export/export_test_support.hpp"

using namespace pdilc;
using Catch::Contains;

namespace {

bool have_command(const std::string& cmd) {
  return std::system(("command -v " + cmd + " >/dev/null 2>&1").c_str()) == 0;
}

// Runs `cmd`, returns its exit status; stdout and stderr go to `log`.
int run(const std::string& cmd, const std::string& log) {
  const int raw = std::system((cmd + " >'" + log + "' 2>&1").c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

// read_file() throws on a missing file; a compile log may not exist yet.
std::string read_file_or_empty(const std::string& path) {
  std::ifstream is(path);
  std::ostringstream os;
  os << is.rdbuf();
  return os.str();
}

// Every whitespace-separated number of a program's output, parsed exactly (strtod).
std::vector<double> numbers_in(const std::string& text) {
  std::vector<double> out;
  std::istringstream is(text);
  std::string tok;
  std::size_t bad = 0;
  while (is >> tok) {
    char* end = nullptr;
    out.push_back(std::strtod(tok.c_str(), &end));
    if (*end != '\0') ++bad;
  }
  REQUIRE(bad == 0);
  return out;
}

std::string c_array(const std::string& type, const std::string& name,
                    const std::vector<double>& v) {
  std::ostringstream os;
  os << "static const " << type << " " << name << "[] = {\n";
  for (std::size_t i = 0; i < v.size(); ++i) os << "  " << exact_c_double(v[i], name) << ",\n";
  os << "};\n";
  return os.str();
}

// Writes NAME.h into `dir`, compiles `program` against it with gcc and with g++, runs both and
// returns the numbers the gcc build printed (the g++ build must print the same text).
std::vector<double> compile_and_run(const std::string& dir, const std::string& program) {
  const std::string src = dir + "/prog.c", log = dir + "/log.txt";
  write_file_atomic(src, program);
  // Including the header into a translation unit that uses nothing of it must not warn either
  // (unused static tables), and including it twice must be harmless (include guard).
  write_file_atomic(dir + "/unused.c",
                    "#include \"hdr.h\"\n#include \"hdr.h\"\nint main(void) { return 0; }\n");
  const std::string flags = "-std=c99 -Wall -Wextra -Werror -pedantic -O2";
  for (const std::string tu : {"unused", "prog"}) {
    const std::string cmd = "gcc " + flags + " -I'" + dir + "' '" + dir + "/" + tu + ".c' -o '" +
                            dir + "/" + tu + "_c' -lm";
    const int rc = run(cmd, log);
    INFO(cmd << "\n" << read_file_or_empty(log));
    REQUIRE(rc == 0);
  }
  {
    const std::string cmd = "g++ -x c++ -std=c++17 -Wall -Wextra -Werror -O2 -I'" + dir + "' '" +
                            src + "' -o '" + dir + "/prog_cxx'";
    INFO(cmd);
    const int rc = run(cmd, log);
    INFO(read_file(log));
    REQUIRE(rc == 0);
  }
  REQUIRE(run("'" + dir + "/prog_c'", dir + "/out_c.txt") == 0);
  REQUIRE(run("'" + dir + "/prog_cxx'", dir + "/out_cxx.txt") == 0);
  CHECK(read_file(dir + "/out_c.txt") == read_file(dir + "/out_cxx.txt"));
  return numbers_in(read_file(dir + "/out_c.txt"));
}

std::string export_header(const TunedConfig& c, MachineUnits u, const std::string& dir) {
  ExportOptions o;
  o.formats = {ExportFormat::c};
  o.out_dir = dir;
  o.name = "hdr";
  o.units = u;
  write_export(render_export(c, "tuned.toml", o), dir);
  return dir + "/hdr.h";
}

std::size_t count_mismatches(const std::vector<double>& got, const std::vector<double>& want) {
  REQUIRE(got.size() == want.size());
  std::size_t bad = 0;
  for (std::size_t i = 0; i < got.size(); ++i)
    if (!(got[i] == want[i])) ++bad;  // identical doubles (no tolerance)
  return bad;
}

}  // namespace

namespace {

// Positions [unit] of one trajectory for the header's controller: the master's commanded
// position (what trial_step and the master's lookup get) and the slave's lookup position.
struct Lookups {
  std::string label;
  std::vector<double> cmd, slave;
};

// The feedforward pdilc applies at every sample k of `lk` (TunedConfig::table_view with the
// rests found on the commanded master position the header sees, p * f [um]), in the header's
// table unit.
std::vector<double> pdilc_values(const TunedConfig& config, const Lookups& lk, double f, bool par) {
  // Serial: the tables are position offsets, exported divided by f; pdilc's lookup runs on the
  // exported tables (interpolation in the unit of the table).
  TunedConfig c = config;
  if (!par)
    for (auto& t : c.feedforward)
      for (double& v : t) v /= f;
  const int m = c.learning.master;
  const std::size_t n = lk.cmd.size();
  std::vector<double> cmd_um(n), slave_um(n), out;
  for (std::size_t k = 0; k < n; ++k) cmd_um[k] = lk.cmd[k] * f, slave_um[k] = lk.slave[k] * f;
  const PositionTable view[2] = {c.table_view(0, cmd_um), c.table_view(1, cmd_um)};
  for (std::size_t k = 0; k < n; ++k)
    for (int a = 0; a < 2; ++a) {
      out.push_back(view[a].at(k, a == m ? cmd_um[k] : slave_um[k]));
    }
  return out;
}

}  // namespace

TEST_CASE("C header: PDILC's hybrid table reproduces the simulator's feedforward exactly",
          "[export][c]") {
  if (!have_command("gcc") || !have_command("g++")) {
    WARN("gcc/g++ not found: the C header test cannot run (install gcc)");
    return;
  }
  // The sample grid at the commanded position and the uniform grid at the measured one, both
  // with their rests in time; and the paper-literal (pinned) table.
  struct Variant {
    Architecture arch;
    PdilcIndex index;
    PdilcEnds ends;
  };
  const auto v = GENERATE(Variant{Architecture::parallel, PdilcIndex::commanded, PdilcEnds::time},
                          Variant{Architecture::serial, PdilcIndex::commanded, PdilcEnds::time},
                          Variant{Architecture::parallel, PdilcIndex::measured, PdilcEnds::time},
                          Variant{Architecture::parallel, PdilcIndex::measured, PdilcEnds::pinned});
  const auto units = GENERATE(MachineUnits::um, MachineUnits::mm, MachineUnits::inch);
  INFO(to_string(v.arch) << ", " << to_string(v.index) << ", " << to_string(v.ends) << ", "
                         << to_string(units));
  const test::LearnedCase& lc = test::learned_case(ControllerKind::pdilc, v.arch, v.index, v.ends);
  const TunedConfig& c = lc.config;
  REQUIRE(c.grid.sample_grid() == (v.index == PdilcIndex::commanded));
  REQUIRE((c.rest_before > 0 && c.rest_after > 0) == (v.ends == PdilcEnds::time));
  const PositionGrid& g = c.grid;
  const double f = um_per_unit(units);
  const bool par = v.arch == Architecture::parallel;
  const std::string dir = test::export_scratch("c_pdilc");
  export_header(c, units, dir);

  const int m = c.learning.master;
  const bool slave_cmd = v.index == PdilcIndex::commanded;
  const auto to_unit = [&](const std::vector<double>& um) {
    std::vector<double> out(um.size());
    for (std::size_t i = 0; i < um.size(); ++i) out[i] = um[i] / f;
    return out;
  };
  // The tuned trajectory with the master positions of the tuned run's last trial, and the same
  // path at 0.8x and 1.25x the speed (a feed override: longer and shorter rests, the nodes
  // passed between samples), the slave looking up at a measured position that lags the
  // commanded one by up to 0.2 µm.
  std::vector<Lookups> runs;
  {
    const std::vector<double>& ref = m == 0 ? lc.trajectory.x : lc.trajectory.y;
    const std::vector<double>& meas = m == 0 ? lc.run.last.x.y : lc.run.last.y.y;
    runs.push_back({"tuned", to_unit(ref), to_unit(slave_cmd ? ref : meas)});
  }
  for (double factor : {0.8, 1.25}) {
    const Trajectory tr = scale_trajectory_time(lc.trajectory, factor);
    const std::vector<double>& ref = m == 0 ? tr.x : tr.y;
    std::vector<double> meas(ref.size());
    for (std::size_t k = 0; k < ref.size(); ++k)
      meas[k] = ref[k] - 0.2 * std::sin(0.01 * static_cast<double>(k)) * std::sin(0.01 * k);
    runs.push_back({"x" + std::to_string(factor), to_unit(ref), to_unit(slave_cmd ? ref : meas)});
  }
  // And stateless probes in the node range (k_start = rest_before, no arrival): on every 97th
  // node, inside cells, just below and above nodes, below and above the grid, far away.
  std::vector<double> probes;
  for (std::size_t i = 0; i < g.nodes; i += 97) {
    const double xi = g.node(i);
    const double next = i + 1 < g.nodes ? g.node(i + 1) : xi + g.dx;
    for (double frac : {0.0, 0.5, 0.999, 1e-12, -1e-6, 1.0 - 1e-6})
      probes.push_back(xi + frac * (next - xi));
  }
  for (double x :
       {g.node(0) - 5 * g.dx, g.node(0) - 1e-3, g.node(0), g.node(g.nodes - 1),
        g.node(g.nodes - 1) + 0.5 * g.dx, g.node(g.nodes - 1) + 10 * g.dx, 1e9, -1e9, 0.0})
    probes.push_back(x);
  const std::vector<double> p_probe = to_unit(probes);
  const long k_probe = static_cast<long>(c.rest_before) + 5;

  std::ostringstream prog;
  prog << "#include <stdio.h>\n#include \"hdr.h\"\n";
  for (std::size_t r = 0; r < runs.size(); ++r)
    prog << c_array("double", "cmd" + std::to_string(r), runs[r].cmd)
         << c_array("double", "slave" + std::to_string(r), runs[r].slave);
  prog << c_array("double", "p_probe", p_probe) << "#define COUNT(a) (sizeof(a) / sizeof((a)[0]))\n"
       << "int main(void) {\n  size_t i;\n  struct hdr_ff_trial t;\n";
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const std::string R = std::to_string(r);
    // x first, then y, per sample.
    prog << "  hdr_ff_trial_begin(&t);\n"
         << "  for (i = 0; i < COUNT(cmd" << R << "); ++i) {\n"
         << "    hdr_ff_trial_step(&t, cmd" << R << "[i]);\n"
         << "    printf(\"%.17g %.17g\\n\", hdr_ff_x_at(&t, " << (m == 0 ? "cmd" : "slave") << R
         << "[i]), hdr_ff_y_at(&t, " << (m == 1 ? "cmd" : "slave") << R << "[i]));\n"
         << "  }\n";
  }
  prog << "  for (i = 0; i < COUNT(p_probe); ++i) printf(\"%.17g %.17g\\n\", "
       << "hdr_ff_value(hdr_ff_x, " << k_probe << ", " << c.rest_before << ", -1, p_probe[i]), "
       << "hdr_ff_value(hdr_ff_y, " << k_probe << ", " << c.rest_before << ", -1, p_probe[i]));\n"
       << "  return 0;\n}\n";
  const std::vector<double> all = compile_and_run(dir, prog.str());
  std::size_t expected = 2 * probes.size();
  for (const auto& r : runs) expected += 2 * r.cmd.size();
  REQUIRE(all.size() == expected);
  std::size_t at = 0;
  for (const auto& r : runs) {
    INFO("trajectory " << r.label);
    const std::vector<double> want = pdilc_values(c, r, f, par);
    const std::vector<double> got(all.begin() + at, all.begin() + at + want.size());
    at += want.size();
    CHECK(count_mismatches(got, want) == 0);
    if (r.label == "tuned" && units == MachineUnits::um) {
      // um: the header sees the simulator's very positions, so it must reproduce the learned
      // signal the simulator applied in the tuned run's last trial, sample by sample.
      const std::vector<double>& lx = lc.run.last.x.l;
      const std::vector<double>& ly = lc.run.last.y.l;
      std::vector<double> applied;
      for (std::size_t k = 0; k < lx.size(); ++k)
        applied.push_back(lx[k]), applied.push_back(ly[k]);
      CHECK(count_mismatches(got, applied) == 0);
    }
  }
  // The probes: PositionTable::at in the node range at the position the header sees, p * f.
  TunedConfig scaled = c;  // the exported tables (serial: divided by f)
  if (!par)
    for (auto& t : scaled.feedforward)
      for (double& val : t) val /= f;
  std::vector<double> want_probe;
  for (std::size_t i = 0; i < probes.size(); ++i)
    for (int a = 0; a < 2; ++a) {
      PositionTable t = scaled.table_view(a, lc.trajectory.size());
      t.k_end = PositionTable::kNever;
      want_probe.push_back(t.at(static_cast<std::size_t>(k_probe), p_probe[i] * f));
    }
  const std::vector<double> got_probe(all.begin() + at, all.end());
  CHECK(count_mismatches(got_probe, want_probe) == 0);
  // The probes really exercise the clamping: 1e9 um is above the grid (its last node), -1e9 um
  // below it (node 0).
  const std::size_t last = probes.size();
  const auto node_value = [&](std::size_t i) {
    const double val = c.feedforward[0][c.rest_before + i];
    return par ? val : val / f;
  };
  CHECK(got_probe[2 * (last - 3)] == node_value(g.nodes - 1));
  CHECK(got_probe[2 * (last - 2)] == node_value(0));
}

TEST_CASE("C header: the TDILC accessor reproduces the simulator's feedforward exactly",
          "[export][c]") {
  if (!have_command("gcc") || !have_command("g++")) {
    WARN("gcc/g++ not found: the C header test cannot run (install gcc)");
    return;
  }
  const auto arch = GENERATE(Architecture::parallel, Architecture::serial);
  const test::LearnedCase& lc = test::learned_case(ControllerKind::tdilc, arch);
  const TunedConfig& c = lc.config;
  const std::string dir = test::export_scratch("c_tdilc");
  export_header(c, MachineUnits::um, dir);
  const long n = static_cast<long>(c.feedforward[0].size());
  std::ostringstream prog;
  prog << "#include <stdio.h>\n#include \"hdr.h\"\n"
       << "int main(void) {\n  long k;\n"
       << "  for (k = -3; k < " << n + 3 << "; ++k)\n"
       << "    printf(\"%.17g\\n%.17g\\n\", hdr_ff_x_at_sample(k), hdr_ff_y_at_sample(k));\n"
       << "  printf(\"%.17g\\n\", HDR_TS_S);\n  return 0;\n}\n";
  const std::vector<double> got = compile_and_run(dir, prog.str());
  REQUIRE(got.size() == 2 * static_cast<std::size_t>(n + 6) + 1);
  CHECK(got.back() == c.stage.ts_s);
  std::size_t bad = 0;
  for (long k = -3; k < n + 3; ++k) {
    const std::size_t row = static_cast<std::size_t>(k + 3);
    const std::size_t idx = static_cast<std::size_t>(std::min(std::max(k, 0L), n - 1));
    // The signal the simulator applied at sample k of the last trial; clamped outside the trial.
    if (got[2 * row] != lc.run.last.x.l[idx]) ++bad;
    if (got[2 * row + 1] != lc.run.last.y.l[idx]) ++bad;
  }
  CHECK(bad == 0);
}
