// pdilc_ff's tables as data: the table file (PREFIX.table) and its layout, and in LinuxCNC's HAL
// the userspace loader pdilc_ff_load with the double buffer of pdilc_ff: a table loaded during a
// trial is played only from the next trial start, a bad table file is refused with one line and
// the active table stays, and master-offset shifts PDILC's lookup.
#include <catch2/catch.hpp>
#include <map>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/export/export_files.hpp"
#include "pdilc/export/linuxcnc_names.hpp"
#include "pdilc/export/linuxcnc_table.hpp"
#include "tests/export/export_test_support.hpp"
#include "tests/export/hal_test_support.hpp"

using namespace pdilc;
using Catch::Matchers::Contains;

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream is(text);
  for (std::string line; std::getline(is, line);) out.push_back(line);
  return out;
}

// The table file's entries read back (after its comments, magic, layout and entries lines).
std::vector<std::pair<double, double>> entries_of(const std::string& text) {
  std::vector<std::pair<double, double>> out;
  bool body = false;
  for (const std::string& line : lines_of(text)) {
    if (line == "end") break;
    if (body) {
      std::istringstream is(line);
      double x = 0, y = 0;
      is >> x >> y;
      out.emplace_back(x, y);
    }
    if (line.rfind("entries ", 0) == 0) body = true;
  }
  return out;
}

ExportedController with_constant_tables(ExportedController x, double vx, double vy) {
  for (double& v : x.axis[0].feedforward) v = vx;
  for (double& v : x.axis[1].feedforward) v = vy;
  return x;
}

// Exports `c` (linuxcnc) into `dir` under the name "tuned" and compiles the loader there.
ExportedController export_with_loader(const TunedConfig& c, const std::string& dir) {
  ExportOptions o;
  o.formats = {ExportFormat::linuxcnc};
  o.out_dir = dir;
  o.name = "tuned";
  write_export(render_export(c, "tuned.toml", o), dir);
  const int rc = test::run_logged(
      "cd " + test::q(dir) + " && halcompile --compile --userspace pdilc_ff_load.c",
      dir + "/loader_build.log");
  INFO(read_file(dir + "/loader_build.log"));
  REQUIRE(rc == 0);
  return make_exported_controller(c, MachineUnits::mm, "tuned.toml");
}

// Runs `steps` (a shell script of halcmd and loader commands, run inside a HAL session with the
// thread started and tuned.hal loaded) and returns its "label value" lines of steps.txt.
std::map<std::string, std::string> run_steps(const std::string& dir, const ExportedController& x,
                                             const std::string& steps) {
  write_file_atomic(dir + "/steps.sh",
                    "set -u\nget() { halcmd -s getp \"$1\"; }\n"
                    "say() { echo \"$1 $2\" >> steps.txt; }\n"
                    "trial() { halcmd sets tuned-ff-enable 0; sleep 0.03; halcmd sets "
                    "tuned-ff-enable 1; sleep 0.05; }\n" +
                        steps);
  write_file_atomic(dir + "/wrapper.hal", "loadrt threads name1=servo-thread period1=" +
                                              std::to_string(x.servo_period_ns) +
                                              "\nsource tuned.hal\nstart\nloadusr -w sh "
                                              "steps.sh\nstop\n");
  {
    test::HalLock lock;
    test::InstalledComponent ff(dir + "/pdilc_ff.comp", dir);
    test::HalSession hal(dir);
    const int rc = hal.run("tuned.ini", "wrapper.hal");
    INFO("halrun exit " << rc << "\nstdout:\n"
                        << read_file(dir + "/halrun.out") << "\nstderr:\n"
                        << read_file(dir + "/halrun.err"));
    REQUIRE(rc == 0);
  }
  std::map<std::string, std::string> got;
  for (const std::string& line : lines_of(read_file(dir + "/steps.txt"))) {
    const auto sp = line.find(' ');
    got[line.substr(0, sp)] = sp == std::string::npos ? "" : line.substr(sp + 1);
  }
  return got;
}

}  // namespace

TEST_CASE("the table file holds both tables exactly with the layout of the component",
          "[export][linuxcnc][table]") {
  const TunedConfig& c = test::learned_config(ControllerKind::pdilc, Architecture::parallel);
  const ExportedController x = make_exported_controller(c, MachineUnits::mm, "t.toml");
  const std::string text = linuxcnc_table_file(x);
  const auto lines = lines_of(text);
  std::size_t first = 0;
  while (first < lines.size() && lines[first].rfind("#", 0) == 0) ++first;
  REQUIRE(lines.size() == first + 3 + x.table_size + 1);
  CHECK(lines[first] == linuxcnc::kTableMagic);
  char layout[32];
  std::snprintf(layout, sizeof layout, "layout 0x%08x", linuxcnc_table_layout(x));
  CHECK(lines[first + 1] == layout);
  CHECK(lines[first + 2] == "entries " + std::to_string(x.table_size));
  CHECK(lines.back() == "end");
  const auto e = entries_of(text);
  REQUIRE(e.size() == x.table_size);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < e.size(); ++i)
    if (e[i].first != x.axis[0].feedforward[i] || e[i].second != x.axis[1].feedforward[i]) ++differ;
  CHECK(differ == 0);  // bit for bit: the shortest exact decimals read back
  // New tables (what pdilc learn writes) keep the layout; another grid or size does not.
  CHECK(linuxcnc_table_layout(with_constant_tables(x, 1.0, 2.0)) == linuxcnc_table_layout(x));
  ExportedController other = x;
  other.rest_before += 1;
  CHECK(linuxcnc_table_layout(other) != linuxcnc_table_layout(x));
  other = x;
  other.grid_um.positions[1] += 1e-9;
  CHECK(linuxcnc_table_layout(other) != linuxcnc_table_layout(x));
  const TunedConfig& t = test::learned_config(ControllerKind::tdilc, Architecture::parallel);
  CHECK(linuxcnc_table_layout(make_exported_controller(t, MachineUnits::mm, "t.toml")) !=
        linuxcnc_table_layout(x));
}

TEST_CASE("pdilc_ff swaps a loaded table in only at a trial start and keeps it on a bad file",
          "[export][linuxcnc][halrun][table]") {
  test::require_linuxcnc();
  const std::string dir = test::export_scratch("table_swap");
  const TunedConfig& c = test::learned_config(ControllerKind::tdilc, Architecture::parallel);
  const ExportedController x = export_with_loader(c, dir);
  const std::size_t n = x.table_size;
  write_file_atomic(dir + "/a.table", linuxcnc_table_file(with_constant_tables(x, 1.5, -1.5)));
  const std::string b = linuxcnc_table_file(with_constant_tables(x, 2.5, -2.5));
  write_file_atomic(dir + "/b.table", b);
  // Bad files, each made from b: cut after a third of its entries, a NaN entry, a layout of
  // another component, and a table of another size.
  const auto lines = lines_of(b);
  std::size_t first = 0;
  while (lines[first].rfind("#", 0) == 0) ++first;
  const std::size_t body = first + 3;  // the line index of entry 0
  std::string cut, nan, layout;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i < body + n / 3) cut += lines[i] + "\n";
    nan += (i == body + 7 ? std::string("nan -2.5") : lines[i]) + "\n";
    layout += (i == first + 1 ? std::string("layout 0x12345678") : lines[i]) + "\n";
  }
  write_file_atomic(dir + "/cut.table", cut);
  write_file_atomic(dir + "/nan.table", nan);
  write_file_atomic(dir + "/layout.table", layout);
  ExportedController shorter = with_constant_tables(x, 3.5, -3.5);
  shorter.table_size = n - 1;
  for (auto& a : shorter.axis) a.feedforward.resize(n - 1);
  write_file_atomic(dir + "/short.table", linuxcnc_table_file(shorter));
  const std::string state =
      "say $1_out \"$(get tuned-ff.out-x) $(get tuned-ff.out-y)\"\n"
      "say $1_state \"$(get tuned-ff.active-buffer) $(get tuned-ff.table-pending) "
      "$(get tuned-ff.tables-swapped)\"\n";
  const auto got =
      run_steps(dir, x,
                "show() {\n" + state +
                    "}\n"
                    "L=./pdilc_ff_load\n"
                    "$L tuned-ff a.table >/dev/null; say load_a $?\n"
                    "show idle\n"
                    "trial; show trial1\n"
                    "$L tuned-ff b.table >/dev/null; say load_b $?\n"  // during trial 1
                    "sleep 0.05; show trial1_after_b\n"
                    "trial; show trial2\n"
                    "for f in cut nan layout short; do\n"
                    "  $L tuned-ff $f.table >/dev/null 2>$f.err; say load_$f $?\n"
                    "  trial; show after_$f\n"
                    "done\n");
  CHECK(got.at("load_a") == "0");
  // Loaded before any trial: pending in the back buffer, zeros played while idle.
  CHECK(got.at("idle_out") == "0 0");
  CHECK(got.at("idle_state") == "0 TRUE 0");
  // Trial 1 plays a (buffer 1).
  CHECK(got.at("trial1_out") == "1.5 -1.5");
  CHECK(got.at("trial1_state") == "1 FALSE 1");
  // b, loaded during trial 1, waits: trial 1 still plays a.
  CHECK(got.at("load_b") == "0");
  CHECK(got.at("trial1_after_b_out") == "1.5 -1.5");
  CHECK(got.at("trial1_after_b_state") == "1 TRUE 1");
  // Trial 2 plays b (buffer 0).
  CHECK(got.at("trial2_out") == "2.5 -2.5");
  CHECK(got.at("trial2_state") == "0 FALSE 2");
  // Each bad file: refused (exit 1), nothing pending, and the next trial still plays b.
  for (const char* f : {"cut", "nan", "layout", "short"}) {
    INFO(f);
    CHECK(got.at(std::string("load_") + f) == "1");
    CHECK(got.at(std::string("after_") + f + "_out") == "2.5 -2.5");
    CHECK(got.at(std::string("after_") + f + "_state") == "0 FALSE 2");
    CHECK(lines_of(read_file(dir + "/" + f + ".err")).size() == 1);
  }
  const std::string N = std::to_string(n);
  CHECK(read_file(dir + "/cut.err") == "pdilc_ff_load: cut.table: line " +
                                           std::to_string(body + n / 3 + 1) + ": entry " +
                                           std::to_string(n / 3) + ": the file ends: expected " +
                                           N + " entries 'x y', then 'end' (truncated?)\n");
  CHECK(read_file(dir + "/nan.err") ==
        "pdilc_ff_load: nan.table: line " + std::to_string(body + 8) +
            ": entry 7: 'nan -2.5': expected two finite numbers x y\n");
  char expected_layout[16];
  std::snprintf(expected_layout, sizeof expected_layout, "0x%08x", linuxcnc_table_layout(x));
  CHECK(read_file(dir + "/layout.err") ==
        std::string("pdilc_ff_load: layout.table: layout 0x12345678: expected ") + expected_layout +
            ", the layout of tuned-ff (a table of another grid, rests or trajectory: export it "
            "from a config of the same tune)\n");
  CHECK(read_file(dir + "/short.err") == "pdilc_ff_load: short.table: " + std::to_string(n - 1) +
                                             " entries: expected " + N +
                                             ", the table size of tuned-ff\n");
}

TEST_CASE("master-offset shifts PDILC's lookup in pdilc_ff: the table follows the work offset",
          "[export][linuxcnc][halrun][table]") {
  test::require_linuxcnc();
  const std::string dir = test::export_scratch("table_offset");
  const TunedConfig c = test::make_short_pdilc_config(dir + "/tri.csv", PdilcIndex::commanded);
  const ExportedController x = export_with_loader(c, dir);
  REQUIRE(x.sample_grid());
  // Two nodes i, j of the master's grid [mm], and the offset D that carries node i onto node j.
  const std::size_t i = x.nodes.size() / 3, j = 2 * x.nodes.size() / 3;
  const double D = x.nodes[j] - x.nodes[i];
  const double at_i = x.axis[0].feedforward[x.rest_before + i];
  const double at_j = x.axis[0].feedforward[x.rest_before + j];
  REQUIRE(std::abs(at_i - at_j) > 1e-3 * std::max(std::abs(at_i), std::abs(at_j)));
  const auto num = [](double v) { return exact_number(v, "position"); };
  const std::string cmd = linuxcnc::axis_signal(Stage::axis_name(x.master), "pos-cmd");
  // A trial with `offset`: the master at its start + D (the rest before), then at node i + D.
  const auto trial = [&](double offset) {
    return "halcmd sets tuned-ff-enable 0\nhalcmd setp tuned-ff.master-offset " + num(offset) +
           "\nhalcmd sets " + cmd + " " + num(x.master_start + D) +
           "\nsleep 0.03\nhalcmd sets tuned-ff-enable 1\nsleep 0.03\nhalcmd sets " + cmd + " " +
           num(x.nodes[i] + D) + "\nsleep 0.03\n";
  };
  const auto got =
      run_steps(dir, x,
                "./pdilc_ff_load tuned-ff tuned.table >/dev/null; say load $?\n" + trial(D) +
                    "say offset_out \"$(get tuned-ff.out-x)\"\n"
                    "say offset_left \"$(get tuned-ff.left-start)\"\n" +
                    trial(0.0) + "say plain_out \"$(get tuned-ff.out-x)\"\n");
  CHECK(got.at("load") == "0");
  CHECK(got.at("offset_left") == "TRUE");
  // With the offset, node i + D is looked up at node i; without, at node j.
  CHECK(std::stod(got.at("offset_out")) == Approx(at_i).epsilon(1e-6));
  CHECK(std::stod(got.at("plain_out")) == Approx(at_j).epsilon(1e-6));
}
