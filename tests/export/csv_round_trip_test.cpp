// The CSV files read back with pdilc's own strict numeric CSV reader: tables element by element,
// the grid or time column, and the gains, equal to the exported controller; and for PDILC a
// lookup written here from the CSV alone (its rows and its "# lookup:" line) gives pdilc's
// feedforward (TunedConfig::table_view) at every sample of the tuned trajectory and of the same
// path at 0.8x and 1.25x the speed.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/compare/time_scaling.hpp"
#include "pdilc/export/export_csv.hpp"
#include "pdilc/export/export_files.hpp"
#include "pdilc/io/csv.hpp"
#include "tests/export/export_test_support.hpp"

using namespace pdilc;

namespace {

// The "# lookup: key=value ..." comment line of the feedforward CSV.
std::map<std::string, std::string> lookup_line(const std::string& text) {
  const auto p = text.find("# lookup: ");
  REQUIRE(p != std::string::npos);
  std::istringstream is(text.substr(p + 10, text.find('\n', p) - p - 10));
  std::map<std::string, std::string> out;
  std::string kv;
  while (is >> kv) {
    const auto eq = kv.find('=');
    REQUIRE(eq != std::string::npos);
    out[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  return out;
}

double num(const std::map<std::string, std::string>& m, const std::string& key) {
  INFO("lookup key " << key);
  REQUIRE(m.count(key) == 1);
  return std::strtod(m.at(key).c_str(), nullptr);
}

// A controller written from the CSV alone (um export: positions in um), as docs/export.md
// describes the table: the rests by the sample count, the nodes by position.
struct CsvController {
  bool samples = false;
  std::size_t rb = 0, m = 0, ra = 0;
  double start = 0, end = 0, tol = 0;
  double x0 = 0, dx = 0;      // the uniform grid
  std::vector<double> x;      // node positions
  std::vector<double> ff[2];  // per axis, every entry
  long k = -1, k_start = -1, k_end = -1;

  void step(double cmd) {
    ++k;
    if (k_start < 0) {
      if (rb == 0 || (k >= 1 && std::abs(cmd - start) > tol)) k_start = k;
    } else if (ra > 0 && k_end < 0 && std::abs(cmd - end) <= tol) {
      k_end = k;
    }
  }
  double at(int axis, double p) const {
    const std::vector<double>& t = ff[axis];
    if (rb > 0 && (k_start < 0 || k < k_start)) return t[std::min<std::size_t>(k, rb - 1)];
    if (ra > 0 && k_end >= 0 && k >= k_end)
      return t[rb + m + std::min<std::size_t>(k - k_end, ra - 1)];
    std::size_t c = 0;  // the last node <= p, clamped
    if (samples) {
      const auto it = std::upper_bound(x.begin(), x.end(), p);
      c = it == x.begin() ? 0 : static_cast<std::size_t>(it - x.begin()) - 1;
    } else {
      const double cell = std::floor((p - x0) / dx + 1e-9);
      c = cell > 0.0 ? std::min<std::size_t>(static_cast<std::size_t>(cell), m - 1) : 0;
    }
    if (!samples || c + 1 >= m || !(p > x[c])) return t[rb + c];
    const double w = std::min(1.0, (p - x[c]) / (x[c + 1] - x[c]));
    return (1.0 - w) * t[rb + c] + w * t[rb + c + 1];
  }
};

}  // namespace

TEST_CASE("export CSV tables and gains read back equal to the config", "[export][csv]") {
  const auto kind = GENERATE(ControllerKind::tdilc, ControllerKind::pdilc);
  const auto units = GENERATE(MachineUnits::um, MachineUnits::mm);
  TunedConfig c = test::learned_config(kind, Architecture::serial);
  c.stage.x.u_limit = 12.5;
  const std::string dir = test::export_scratch("csv");
  ExportOptions o;
  o.formats = {ExportFormat::csv};
  o.out_dir = dir;
  o.name = "t";
  o.units = units;
  const auto paths = write_export(render_export(c, "tuned.toml", o), dir);
  REQUIRE(paths.size() == 2);
  const ExportedController x = make_exported_controller(c, units, "tuned.toml");
  const double f = um_per_unit(units);

  const CsvColumns ff = read_numeric_csv(dir + "/t_ff.csv", feedforward_csv_header(x));
  REQUIRE(ff.rows() == c.feedforward[0].size());
  const bool pd = kind == ControllerKind::pdilc;
  const std::size_t value_col = pd ? 4 : 2;
  std::size_t bad = 0;
  for (std::size_t i = 0; i < ff.rows(); ++i) {
    if (ff.columns[0][i] != static_cast<double>(i)) ++bad;
    if (pd) {
      // part, index and position of each entry of the hybrid table.
      const std::size_t rb = c.rest_before, m = c.grid.nodes;
      const double part = i < rb ? 0 : (i < rb + m ? 1 : 2);
      const double index = i < rb ? i : (i < rb + m ? i - rb : i - rb - m);
      const double pos =
          i < rb ? c.master_start_um : (i < rb + m ? c.grid.node(i - rb) : c.master_end_um);
      if (ff.columns[1][i] != part || ff.columns[2][i] != index || ff.columns[3][i] != pos / f)
        ++bad;
    } else if (std::abs(ff.columns[1][i] - i * c.stage.ts_s) > 1e-12 * (1.0 + i)) {
      ++bad;
    }
    // Serial architecture: the table is a position offset, so it is divided by f.
    if (ff.columns[value_col][i] != c.feedforward[0][i] / f ||
        ff.columns[value_col + 1][i] != c.feedforward[1][i] / f)
      ++bad;
  }
  CHECK(bad == 0);

  const CsvColumns g = read_numeric_csv(dir + "/t_gains.csv", gains_csv_header());
  REQUIRE(g.rows() == 2);
  for (int a = 0; a < 2; ++a) {
    INFO("axis " << a);
    const AxisModel& m = c.stage.axis(a);
    CHECK(g.columns[0][a] == a);
    CHECK(g.columns[1][a] == m.feedback.kp * f);
    CHECK(g.columns[2][a] == m.feedback.ki * f);
    CHECK(g.columns[3][a] == m.feedback.kd * f);
    CHECK(g.columns[4][a] == (m.u_limit ? *m.u_limit : 0.0));
    CHECK(g.columns[5][a] == x.axis[a].learning.kp);
    CHECK(g.columns[8][a] == x.axis[a].coeffs.a);
    CHECK(g.columns[9][a] == x.axis[a].coeffs.b);
    CHECK(g.columns[10][a] == c.certificate[a].spectral_radius);
    CHECK(g.columns[11][a] == c.certificate[a].norm2);
    CHECK(g.columns[12][a] == c.certificate[a].freq_sup);
  }
}

TEST_CASE("a lookup written from the CSV alone is pdilc's, also under a feed override",
          "[export][csv]") {
  const auto index = GENERATE(PdilcIndex::commanded, PdilcIndex::measured);
  INFO("index " << to_string(index));
  const test::LearnedCase& lc =
      test::learned_case(ControllerKind::pdilc, Architecture::parallel, index);
  const TunedConfig& c = lc.config;
  REQUIRE(c.rest_before > 0);
  REQUIRE(c.rest_after > 0);
  const std::string dir = test::export_scratch("csv_lookup");
  ExportOptions o;
  o.formats = {ExportFormat::csv};
  o.out_dir = dir;
  o.name = "t";
  o.units = MachineUnits::um;
  write_export(render_export(c, "tuned.toml", o), dir);
  const ExportedController x = make_exported_controller(c, o.units, "tuned.toml");
  const std::string path = dir + "/t_ff.csv";
  const auto kv = lookup_line(read_file(path));
  const CsvColumns ff = read_numeric_csv(path, feedforward_csv_header(x));

  CsvController ctl;
  ctl.samples = kv.at("grid") == "samples";
  ctl.rb = static_cast<std::size_t>(num(kv, "rest_before"));
  ctl.m = static_cast<std::size_t>(num(kv, "nodes"));
  ctl.ra = static_cast<std::size_t>(num(kv, "rest_after"));
  ctl.start = num(kv, "master_start_um");
  ctl.end = num(kv, "master_end_um");
  ctl.tol = num(kv, "tolerance_um");
  ctl.x0 = num(kv, "x0_um");
  ctl.dx = num(kv, "dx_um");
  CHECK(kv.at("slave") == to_string(index));
  CHECK(ctl.samples == (index == PdilcIndex::commanded));
  for (std::size_t i = 0; i < ff.rows(); ++i) {
    if (ff.columns[1][i] == 1) ctl.x.push_back(ff.columns[3][i]);
    ctl.ff[0].push_back(ff.columns[4][i]);
    ctl.ff[1].push_back(ff.columns[5][i]);
  }
  REQUIRE(ctl.x.size() == ctl.m);
  REQUIRE(ctl.rb + ctl.m + ctl.ra == ff.rows());

  const int m = c.learning.master;
  for (double factor : {1.0, 0.8, 1.25}) {
    INFO("speed x" << factor);
    const Trajectory tr = scale_trajectory_time(lc.trajectory, factor);
    const std::vector<double>& ref = m == 0 ? tr.x : tr.y;
    // The slave's lookup position: the commanded one, or a measured one lagging it by up to
    // 0.2 um.
    std::vector<double> slave(ref.size());
    for (std::size_t k = 0; k < ref.size(); ++k)
      slave[k] = index == PdilcIndex::commanded
                     ? ref[k]
                     : ref[k] - 0.2 * std::pow(std::sin(0.01 * static_cast<double>(k)), 2);
    CsvController t = ctl;
    const PositionTable view[2] = {c.table_view(0, ref), c.table_view(1, ref)};
    std::size_t bad = 0, in_rests = 0;
    for (std::size_t k = 0; k < ref.size(); ++k) {
      t.step(ref[k]);
      for (int a = 0; a < 2; ++a) {
        const double p = a == m ? ref[k] : slave[k];
        if (t.at(a, p) != view[a].at(k, p)) ++bad;
        if (a == 0 && (k < view[0].k_start || k >= view[0].k_end)) ++in_rests;
      }
    }
    CHECK(bad == 0);
    CHECK(in_rests > 0);
  }
}
