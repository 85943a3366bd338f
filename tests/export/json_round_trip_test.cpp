// The JSON document read back (nlohmann) equals the config, value by value and table element by
// element: bit for bit in um (no conversion), and in mm/inch equal to the documented conversion,
// which is itself checked against physics (the same PID output and learning update in either
// unit system).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/compare/time_scaling.hpp"
#include "pdilc/export/export_files.hpp"
#include "pdilc/export/export_json.hpp"
#include "tests/export/export_test_support.hpp"

using namespace pdilc;
using Catch::Contains;
using nlohmann::json;

namespace {

json write_and_read(const TunedConfig& c, MachineUnits u, const std::string& dir) {
  ExportOptions o;
  o.formats = {ExportFormat::json};
  o.out_dir = dir;
  o.name = "rt";
  o.units = u;
  const auto paths = write_export(render_export(c, "tuned.toml", o), dir);
  REQUIRE(paths.size() == 1);
  return json::parse(read_file(paths[0]));
}

// v * f^n exactly as the documented conversion states it (repeated * or / by f).
double conv(double v, double f, int n) {
  for (; n > 0; --n) v *= f;
  for (; n < 0; ++n) v /= f;
  return v;
}

void check_document(const TunedConfig& c, MachineUnits units, const json& j) {
  const double f = um_per_unit(units);
  const bool pd = c.learning.controller == ControllerKind::pdilc;
  // The learning step: Δx on the uniform grid (a length), Ts otherwise.
  const bool len = pd && !c.grid.sample_grid();
  const bool par = c.learning.architecture == Architecture::parallel;
  const int s = par ? 0 : -1;
  CHECK(j.at("schema") == "pdilc-controller-export");
  CHECK(j.at("schema_version") == 2);
  CHECK(j.at("source").at("created") == c.created);
  CHECK(j.at("source").at("notes") == c.notes);
  CHECK(j.at("source").at("kind") == "pdilc-tuned-config");
  CHECK(j.at("stage").at("name") == c.stage.name);
  CHECK(j.at("scenario").at("trajectory") == c.trajectory);
  CHECK(j.at("units").at("position") == to_string(units));
  CHECK(j.at("units").at("um_per_position_unit").get<double>() == f);
  CHECK(j.at("units").at("feedforward") == (par ? "input units" : to_string(units)));
  CHECK(j.at("sample_time_s").get<double>() == c.stage.ts_s);
  CHECK(j.at("servo_period_ns").get<long>() == std::lround(c.stage.ts_s * 1e9));
  const json& L = j.at("learning");
  CHECK(L.at("controller") == to_string(c.learning.controller));
  CHECK(L.at("architecture") == to_string(c.learning.architecture));
  CHECK(L.at("q") == c.learning.q.to_string());
  CHECK(L.at("lead").get<int>() == c.learning.lead);
  CHECK(L.at("iterations").get<int>() == c.learning.iterations);
  CHECK(L.at("master") == (c.learning.master == 0 ? "x" : "y"));
  CHECK(L.at("step").at("value").get<double>() == (len ? conv(c.grid.dx, f, -1) : c.stage.ts_s));
  const json& ff = j.at("feedforward");
  CHECK(ff.at("index") == (pd ? "master_position" : "time"));
  CHECK(ff.at("size").get<std::size_t>() == c.feedforward[0].size());
  if (pd) {
    const json& g = ff.at("grid");
    CHECK(g.at("x0_um").get<double>() == c.grid.x0);
    CHECK(g.at("dx_um").get<double>() == c.grid.dx);
    CHECK(g.at("nodes").get<std::size_t>() == c.grid.nodes);
    CHECK(g.at("x0").get<double>() == conv(c.grid.x0, f, -1));
    CHECK(g.at("dx").get<double>() == conv(c.grid.dx, f, -1));
    CHECK(g.at("kind") == (c.grid.sample_grid() ? "samples" : "uniform"));
    if (c.grid.sample_grid()) {
      CHECK(g.at("positions_um").get<std::vector<double>>() == c.grid.positions);
      const auto pos = g.at("positions").get<std::vector<double>>();
      REQUIRE(pos.size() == c.grid.nodes);
      std::size_t off = 0;
      for (std::size_t i = 0; i < pos.size(); ++i)
        off += pos[i] != conv(c.grid.positions[i], f, -1);
      CHECK(off == 0);
    }
    const json& lay = ff.at("layout");
    CHECK(lay.at("rest_before").get<std::size_t>() == c.rest_before);
    CHECK(lay.at("nodes").get<std::size_t>() == c.grid.nodes);
    CHECK(lay.at("rest_after").get<std::size_t>() == c.rest_after);
    CHECK(lay.at("ends") == to_string(c.learning.ends));
    const json& arr = ff.at("arrival");
    CHECK(arr.at("start_um").get<double>() == c.master_start_um);
    CHECK(arr.at("end_um").get<double>() == c.master_end_um);
    CHECK(arr.at("tolerance_um").get<double>() ==
          1e-9 * std::max(1.0, c.master_end_um - c.master_start_um));
    CHECK(arr.at("start").get<double>() == conv(c.master_start_um, f, -1));
    CHECK(arr.at("end").get<double>() == conv(c.master_end_um, f, -1));
    CHECK(ff.at("slave_index") == to_string(c.learning.index));
  } else {
    CHECK(ff.at("ts_s").get<double>() == c.stage.ts_s);
  }
  for (int a = 0; a < 2; ++a) {
    const std::string ax = Stage::axis_name(a);
    INFO("axis " << ax << ", units " << to_string(units));
    const AxisModel& m = c.stage.axis(a);
    const json& p = j.at("pid").at("axes").at(ax);
    CHECK(p.at("joint").get<int>() == a);
    CHECK(p.at("kp").get<double>() == conv(m.feedback.kp, f, 1));
    CHECK(p.at("ki").get<double>() == conv(m.feedback.ki, f, 1));
    CHECK(p.at("kd").get<double>() == conv(m.feedback.kd, f, 1));
    CHECK(p.at("u_limit").is_null() == !m.u_limit);
    if (m.u_limit) CHECK(p.at("u_limit").get<double>() == *m.u_limit);
    const json& l = L.at("axes").at(ax);
    const double step = len ? c.grid.dx : c.stage.ts_s;
    const LearningCoefficients ab = LearningCoefficients::from(m.learning, step);
    CHECK(l.at("kp").get<double>() == conv(m.learning.kp, f, 1 + s));
    CHECK(l.at("ki").get<double>() == conv(m.learning.ki, f, (len ? 2 : 1) + s));
    CHECK(l.at("kd").get<double>() == conv(m.learning.kd, f, (len ? 0 : 1) + s));
    CHECK(l.at("a").get<double>() == conv(ab.a, f, 1 + s));
    CHECK(l.at("b").get<double>() == conv(ab.b, f, 1 + s));
    const json& table = ff.at("tables").at(ax);
    REQUIRE(table.size() == c.feedforward[a].size());
    std::size_t mismatches = 0;
    for (std::size_t i = 0; i < table.size(); ++i)
      if (table[i].get<double>() != conv(c.feedforward[a][i], f, s)) ++mismatches;
    CHECK(mismatches == 0);
    const json& cert = j.at("certificate").at(ax);
    CHECK(cert.at("spectral_radius").get<double>() == c.certificate[a].spectral_radius);
    CHECK(cert.at("norm2").get<double>() == c.certificate[a].norm2);
    CHECK(cert.at("freq_sup").get<double>() == c.certificate[a].freq_sup);
  }
  CHECK(j.at("result").at("rms_contour").get<double>() == conv(c.rms_contour, f, -1));
  CHECK(j.at("result").at("baseline_rms_contour").get<double>() ==
        conv(c.baseline_rms_contour, f, -1));
}

}  // namespace

TEST_CASE("export JSON round trip: every value and table element equals the config",
          "[export][json]") {
  const auto kind = GENERATE(ControllerKind::tdilc, ControllerKind::pdilc);
  const auto arch = GENERATE(Architecture::parallel, Architecture::serial);
  const auto units = GENERATE(MachineUnits::um, MachineUnits::mm, MachineUnits::inch);
  // PDILC: the sample grid (index commanded) and the uniform grid (index measured).
  const auto index = GENERATE(PdilcIndex::commanded, PdilcIndex::measured);
  if (kind == ControllerKind::tdilc && index == PdilcIndex::measured) return;
  const TunedConfig& c = test::learned_config(kind, arch, index);
  // The learned tables are not trivial: the run learned something.
  REQUIRE(std::abs(c.feedforward[1][c.feedforward[1].size() / 2]) > 0.0);
  const json j = write_and_read(c, units, test::export_scratch("json"));
  check_document(c, units, j);
}

TEST_CASE("export JSON in um holds the config's numbers bit for bit", "[export][json]") {
  const TunedConfig& c = test::learned_config(ControllerKind::pdilc, Architecture::parallel);
  const json j = write_and_read(c, MachineUnits::um, test::export_scratch("json_um"));
  for (int a = 0; a < 2; ++a) {
    const std::string ax = Stage::axis_name(a);
    CHECK(j["pid"]["axes"][ax]["kp"].get<double>() == c.stage.axis(a).feedback.kp);
    CHECK(j["learning"]["axes"][ax]["ki"].get<double>() == c.stage.axis(a).learning.ki);
    CHECK(j["feedforward"]["tables"][ax].get<std::vector<double>>() == c.feedforward[a]);
  }
}

TEST_CASE("export units: converted gains give the same controller output in machine units",
          "[export][units]") {
  // Independent of the conversion code: the PID of README "Loop semantics" and the learning
  // update of eq. (20) evaluated on the same signals in um and in machine units must agree.
  const auto kind = GENERATE(ControllerKind::tdilc, ControllerKind::pdilc);
  const auto arch = GENERATE(Architecture::parallel, Architecture::serial);
  const TunedConfig& c = test::learned_config(kind, arch);
  const bool pd = kind == ControllerKind::pdilc && !c.grid.sample_grid();  // h = Δx
  for (MachineUnits u : {MachineUnits::mm, MachineUnits::inch}) {
    const double f = um_per_unit(u);
    const ExportedController x = make_exported_controller(c, u, "t.toml");
    for (int a = 0; a < 2; ++a) {
      INFO("axis " << a << " units " << to_string(u));
      const PidGains& g0 = c.stage.axis(a).feedback;
      const PidGains& g1 = x.axis[a].feedback;
      const double ts = c.stage.ts_s;
      // An error sequence [um] and the PID output on it, in both unit systems.
      double s0 = 0, s1 = 0, e0p = 0, e1p = 0;
      for (int k = 0; k < 50; ++k) {
        const double e0 = 3.0 * std::sin(0.3 * k) + 0.1 * k;  // [um]
        const double e1 = e0 / f;                             // [unit]
        s0 += e0, s1 += e1;
        const double u0 = g0.kp * e0 + g0.ki * ts * s0 + g0.kd * (e0 - e0p) / ts;
        const double u1 = g1.kp * e1 + g1.ki * ts * s1 + g1.kd * (e1 - e1p) / ts;
        REQUIRE(u1 == Approx(u0).epsilon(1e-12).margin(1e-12));
        e0p = e0, e1p = e1;
      }
      // eq. (20): a and b recomputed from the exported learning gains and step are the exported
      // a and b, and a e + b e' gives the learned-signal increment in its exported unit.
      const LearningCoefficients ab = LearningCoefficients::from(x.axis[a].learning, x.step);
      CHECK(ab.a == Approx(x.axis[a].coeffs.a).epsilon(1e-12).margin(1e-15));
      CHECK(ab.b == Approx(x.axis[a].coeffs.b).epsilon(1e-12).margin(1e-15));
      const double step_native = pd ? c.grid.dx : ts;
      const LearningCoefficients ab0 =
          LearningCoefficients::from(c.stage.axis(a).learning, step_native);
      const double e_um = 2.5, e_prev_um = -1.25;
      const double dl_native = ab0.a * e_um + ab0.b * e_prev_um;  // [input units] or [um]
      const double dl_unit = x.axis[a].coeffs.a * e_um / f + x.axis[a].coeffs.b * e_prev_um / f;
      const double expected = arch == Architecture::parallel ? dl_native : dl_native / f;
      CHECK(dl_unit == Approx(expected).epsilon(1e-12).margin(1e-15));
    }
  }
}

TEST_CASE("a lookup written from the JSON alone is pdilc's, also under a feed override",
          "[export][json]") {
  // The document's own numbers (layout, grid, arrival rule in its µm fields; the parallel
  // architecture's tables, which no unit changes) and its rule, written out here, against
  // TunedConfig::table_view at every sample of the tuned trajectory and of the same path at 0.8x
  // and 1.25x the speed.
  const auto index = GENERATE(PdilcIndex::commanded, PdilcIndex::measured);
  const auto units = GENERATE(MachineUnits::um, MachineUnits::mm);
  INFO("index " << to_string(index) << ", " << to_string(units));
  const test::LearnedCase& lc =
      test::learned_case(ControllerKind::pdilc, Architecture::parallel, index);
  const TunedConfig& c = lc.config;
  const json j = write_and_read(c, units, test::export_scratch("json_lookup"));
  const json& ff = j.at("feedforward");
  const double f = j.at("units").at("um_per_position_unit").get<double>();
  const auto rb = ff.at("layout").at("rest_before").get<std::size_t>();
  const auto nodes = ff.at("layout").at("nodes").get<std::size_t>();
  const auto ra = ff.at("layout").at("rest_after").get<std::size_t>();
  const bool samples = ff.at("grid").at("kind") == "samples";
  const double x0 = ff.at("grid").at("x0_um").get<double>();
  const double dx = ff.at("grid").at("dx_um").get<double>();
  const std::vector<double> pos =
      samples ? ff.at("grid").at("positions_um").get<std::vector<double>>() : std::vector<double>{};
  const double start = ff.at("arrival").at("start_um").get<double>();
  const double end = ff.at("arrival").at("end_um").get<double>();
  const double tol = ff.at("arrival").at("tolerance_um").get<double>();
  const std::vector<double> table[2] = {ff.at("tables").at("x").get<std::vector<double>>(),
                                        ff.at("tables").at("y").get<std::vector<double>>()};
  REQUIRE(rb > 0);
  REQUIRE(ra > 0);
  REQUIRE(table[0].size() == rb + nodes + ra);
  const int m = c.learning.master;
  const std::string mx = Stage::axis_name(m);
  const bool slave_cmd = ff.at("lookup_position").at(Stage::axis_name(1 - m)) == "commanded";
  CHECK(ff.at("lookup_position").at(mx) == "commanded");
  CHECK(slave_cmd == (index == PdilcIndex::commanded));
  const auto value = [&](int a, long k, long ks, long ke, double p_um) {
    std::size_t e;
    if (ks < 0 || k < ks) {
      e = std::min<std::size_t>(k, rb - 1);
    } else if (ke >= 0 && k >= ke) {
      e = rb + nodes + std::min<std::size_t>(k - ke, ra - 1);
    } else {
      std::size_t cell = 0;
      if (samples) {
        const auto it = std::upper_bound(pos.begin(), pos.end(), p_um);
        cell = it == pos.begin() ? 0 : static_cast<std::size_t>(it - pos.begin()) - 1;
      } else {
        const double cl = std::floor((p_um - x0) / dx + 1e-9);
        cell = cl > 0.0 ? std::min<std::size_t>(static_cast<std::size_t>(cl), nodes - 1) : 0;
      }
      e = rb + cell;
      if (samples && cell + 1 < nodes && p_um > pos[cell]) {
        const double w = std::min(1.0, (p_um - pos[cell]) / (pos[cell + 1] - pos[cell]));
        return (1.0 - w) * table[a][e] + w * table[a][e + 1];
      }
    }
    return table[a][e];
  };
  for (double factor : {1.0, 0.8, 1.25}) {
    INFO("speed x" << factor);
    const Trajectory tr = scale_trajectory_time(lc.trajectory, factor);
    // The positions a controller in `units` sees, back in µm as the document's rule says.
    std::vector<double> ref(tr.size()), slave(tr.size());
    const std::vector<double>& r_um = m == 0 ? tr.x : tr.y;
    for (std::size_t k = 0; k < tr.size(); ++k) {
      ref[k] = r_um[k] / f * f;
      const double lag =
          slave_cmd ? 0.0 : 0.2 * std::pow(std::sin(0.01 * static_cast<double>(k)), 2);
      slave[k] = (r_um[k] - lag) / f * f;
    }
    const PositionTable view[2] = {c.table_view(0, ref), c.table_view(1, ref)};
    long ks = -1, ke = -1;
    std::size_t bad = 0;
    for (std::size_t k = 0; k < ref.size(); ++k) {
      const long kk = static_cast<long>(k);
      if (ks < 0) {
        if (kk >= 1 && std::abs(ref[k] - start) > tol) ks = kk;
      } else if (ke < 0 && std::abs(ref[k] - end) <= tol) {
        ke = kk;
      }
      for (int a = 0; a < 2; ++a) {
        const double p = a == m ? ref[k] : slave[k];
        if (value(a, kk, ks, ke, p) != view[a].at(k, p)) ++bad;
      }
    }
    CHECK(bad == 0);
    CHECK(ks > 0);
    CHECK(ke > ks);
  }
}
