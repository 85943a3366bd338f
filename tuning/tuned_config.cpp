#include "pdilc/tuning/tuned_config.hpp"

#include <cmath>
#include <ctime>
#include <iomanip>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/size_limits.hpp"
#include "pdilc/io/toml_fields.hpp"
#include "pdilc/io/toml_writer.hpp"
#include "pdilc/learning/master_rests.hpp"
#include "pdilc/plants/stage_file.hpp"

namespace pdilc {
namespace {

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

void TunedConfig::validate() const {
  stage.validate();
  learning.validate();
  require(learning.controller != ControllerKind::fb,
          "tuned config: learning.controller = ", to_string(learning.controller),
          ": expected tdilc, pdilc or ccilc");
  const bool cc = learning.controller == ControllerKind::ccilc;
  require(!cc || learning.gains_contour,
          "tuned config: learning.contour: missing: a ccilc config holds its contour gains");
  if (learning.gains_contour) learning.gains_contour->validate("tuned config: learning.contour");
  require(cc == coupled_certificate.has_value(), "tuned config: result.certificate.coupled: ",
          cc ? "missing: a ccilc config is certified by its joint iteration"
             : "present: only a ccilc config has a joint iteration");
  if (coupled_certificate)
    require(std::isfinite(coupled_certificate->spectral_radius) &&
                std::isfinite(coupled_certificate->norm2) &&
                std::isfinite(coupled_certificate->freq_sup),
            "tuned config: certificate.coupled: not finite");
  require(!learning.law.model_based(), "tuned config: learning law ", learning.law.to_string(),
          ": a tuned config holds a PD-type law (eq. (20))");
  for (int a = 0; a < 2; ++a) {
    const std::string axis = Stage::axis_name(a);
    require(!feedforward[a].empty(), "tuned config: feedforward.", axis, ": empty table");
    for (std::size_t i = 0; i < feedforward[a].size(); ++i)
      require(std::isfinite(feedforward[a][i]), "tuned config: feedforward.", axis, "[", i,
              "] is not finite");
    require(std::isfinite(certificate[a].spectral_radius) && std::isfinite(certificate[a].norm2) &&
                std::isfinite(certificate[a].freq_sup),
            "tuned config: certificate.", axis, ": not finite");
  }
  require(feedforward[0].size() == feedforward[1].size(), "tuned config: feedforward.x has ",
          feedforward[0].size(), " entries and feedforward.y ", feedforward[1].size(),
          ": expected the same length");
  if (learning.controller == ControllerKind::pdilc) {
    require(std::isfinite(grid.dx) && grid.dx > 0.0, "tuned config: feedforward.dx_um = ", grid.dx,
            ": expected > 0");
    require(!grid.sample_grid() || grid.positions.size() == grid.nodes,
            "tuned config: feedforward.nodes_um has ", grid.positions.size(),
            " positions: expected nodes = ", grid.nodes);
    require(grid.nodes + rest_before + rest_after == feedforward[0].size(),
            "tuned config: feedforward.nodes = ", grid.nodes, " with rest_before = ", rest_before,
            " and rest_after = ", rest_after, " but the tables have ", feedforward[0].size(),
            " entries");
    require(learning.ends == PdilcEnds::time || rest_before + rest_after == 0,
            "tuned config: learning.ends = pinned has no time-indexed rests, but rest_before = ",
            rest_before, ", rest_after = ", rest_after);
    // With the rests in time the master's reference rests at its start for at least one
    // sample (find_rests: the rest before ends at sample 1 at the earliest).
    require(learning.ends == PdilcEnds::pinned || rest_before >= 1,
            "tuned config: feedforward.rest_before = 0 with learning.ends = time: expected at "
            "least 1 (the sample the trial starts at, before the master leaves its start)");
    require(std::isfinite(master_start_um) && std::isfinite(master_end_um) &&
                master_end_um > master_start_um,
            "tuned config: feedforward.master_start_um = ", master_start_um,
            ", master_end_um = ", master_end_um, ": expected finite, end beyond start");
    const double tol = rest_tolerance_um(master_start_um, master_end_um);
    require(
        grid.node(0) >= master_start_um - tol && grid.node(grid.nodes - 1) <= master_end_um + tol,
        "tuned config: the grid's nodes reach from ", grid.node(0), " to ",
        grid.node(grid.nodes - 1),
        " µm, outside the master's travel from master_start_um = ", master_start_um,
        " to master_end_um = ", master_end_um, " µm");
  }
  for (double v : {rms_x, rms_y, rms_contour, baseline_rms_contour})
    require(std::isfinite(v) && v >= 0.0, "tuned config: result: an RMS value is ", v,
            ": expected finite and >= 0");
}

std::string tuned_config_to_toml(const TunedConfig& c) {
  c.validate();
  const auto& L = c.learning;
  TomlWriter w("tuned config");
  w.comment(
      "pdilc tuned configuration (read by `pdilc export`). Units: position [µm], time [s],\n"
      "controller output [input units]; feedforward tables as applied in the trial of\n"
      "[result] (feedforward.source: the learning limit, or the last of the tuned run's trials).");
  w.text("kind", TunedConfig::kKind)
      .integer("version", TunedConfig::kVersion)
      .text("created", c.created)
      .text("notes", c.notes);
  w.table("scenario")
      .text("trajectory", c.trajectory)
      .text("description", c.trajectory_description)
      .text("integrator", c.integrator);
  w.table("learning")
      .text("controller", to_string(L.controller))
      .text("architecture", to_string(L.architecture))
      .text("q", L.q.to_string())
      .integer("lead", L.lead)
      .integer("iterations", L.iterations)
      .text("master", L.master == 0 ? "x" : "y");
  if (L.controller == ControllerKind::pdilc)
    w.text("ends", to_string(L.ends)).text("index", to_string(L.index));
  if (L.dx_um) w.number("dx_um", *L.dx_um);
  if (L.controller == ControllerKind::ccilc) {
    w.text("coupling", to_string(L.coupling));
    w.table("learning.contour")
        .number("kp", L.gains_contour->kp)
        .number("ki", L.gains_contour->ki)
        .number("kd", L.gains_contour->kd);
  }
  w.table("result")
      .number("rms_x", c.rms_x)
      .number("rms_y", c.rms_y)
      .number("rms_contour", c.rms_contour)
      .number("baseline_rms_contour", c.baseline_rms_contour);
  for (int a = 0; a < 2; ++a)
    w.table(std::string("result.certificate.") + Stage::axis_name(a))
        .number("spectral_radius", c.certificate[a].spectral_radius)
        .number("norm2", c.certificate[a].norm2)
        .number("freq_sup", c.certificate[a].freq_sup);
  if (c.coupled_certificate)
    w.table("result.certificate.coupled")
        .number("spectral_radius", c.coupled_certificate->spectral_radius)
        .number("norm2", c.coupled_certificate->norm2)
        .number("freq_sup", c.coupled_certificate->freq_sup);
  write_stage(w, c.stage, "stage");
  w.table("feedforward").text("source", c.feedforward_source);
  if (L.controller == ControllerKind::pdilc) {
    w.text("index", "master_position")
        .text("grid", c.grid.sample_grid() ? "samples" : "uniform")
        .number("x0_um", c.grid.x0)
        .number("dx_um", c.grid.dx)
        .integer("nodes", static_cast<long long>(c.grid.nodes))
        .integer("rest_before", static_cast<long long>(c.rest_before))
        .integer("rest_after", static_cast<long long>(c.rest_after))
        .number("master_start_um", c.master_start_um)
        .number("master_end_um", c.master_end_um);
    // The sample grid's nodes: the master reference's positions while it moves [µm].
    if (c.grid.sample_grid()) w.numbers("nodes_um", c.grid.positions, 8);
  } else
    w.text("index", "time")
        .number("ts_s", c.stage.ts_s)
        .integer("samples", static_cast<long long>(c.feedforward[0].size()));
  w.numbers("x", c.feedforward[0], 8).numbers("y", c.feedforward[1], 8);
  return w.str();
}

void write_tuned_config(const std::string& path, const TunedConfig& c) {
  write_file_atomic(path, tuned_config_to_toml(c));
}

TunedConfig parse_tuned_config(const std::string& text, const std::string& name) {
  const TomlValue doc = parse_toml_text(text, name);
  const TomlTable root(doc, "");
  if (root.string_or("kind", "") != TunedConfig::kKind)
    fail(name, ": not a pdilc tuned config (expected kind = \"", TunedConfig::kKind,
         "\" as written by `pdilc tune`)");
  root.allow_only({"kind", "version", "created", "notes", "scenario", "learning", "result", "stage",
                   "feedforward"});
  const long version = root.integer_or("version", 0L);
  if (version != TunedConfig::kVersion)
    root.fail_at("version", "expected " + std::to_string(TunedConfig::kVersion) + ", got " +
                                std::to_string(version));
  TunedConfig c;
  c.created = root.string_or("created", "");
  c.notes = root.string_or("notes", "");
  const TomlTable sc = root.table("scenario");
  sc.allow_only({"trajectory", "description", "integrator"});
  c.trajectory = sc.string_or("trajectory", "triangle");
  c.trajectory_description = sc.string_or("description", "");
  c.integrator = sc.string_or("integrator", "exact");
  const TomlTable l = root.table("learning");
  l.allow_only({"controller", "architecture", "q", "lead", "iterations", "master", "ends", "index",
                "dx_um", "coupling", "contour"});
  try {
    c.learning.controller = parse_controller(l.string_or("controller", ""));
    c.learning.architecture = parse_architecture(l.string_or("architecture", "parallel"));
    c.learning.q = QFilterSpec::parse(l.string_or("q", "none"));
  } catch (const Error& e) {
    fail(toml_where(l.value()), ": learning: ", e.what());
  }
  c.learning.lead = l.integer_or<int>("lead", 1, kMaxTrialSamples, 1);
  c.learning.iterations = l.integer_or<int>("iterations", 1, LearningSettings::kMaxIterations, 100);
  const std::string m = l.string_or("master", "x");
  if (m != "x" && m != "y") l.fail_at("master", "expected \"x\" or \"y\"");
  c.learning.master = m == "x" ? 0 : 1;
  // Configs written before the rests were learned in time have no `ends`: they were pinned.
  const std::string ends = l.string_or("ends", "pinned");
  if (ends != "time" && ends != "pinned") l.fail_at("ends", "expected \"time\" or \"pinned\"");
  c.learning.ends = parse_pdilc_ends(ends);
  // ... and no `index`: their slave looked its table up at the measured master position.
  const std::string index_text = l.string_or("index", "measured");
  if (index_text != "commanded" && index_text != "measured")
    l.fail_at("index", "expected \"commanded\" or \"measured\"");
  c.learning.index = parse_pdilc_index(index_text);
  c.learning.dx_um = l.optional_number("dx_um");
  const bool cc = c.learning.controller == ControllerKind::ccilc;
  if (cc != l.has("coupling"))
    l.fail_at("coupling", cc ? "missing: expected the estimator of a ccilc config's coupling gains"
                             : "only a ccilc config has coupling gains");
  if (cc) {
    try {
      c.learning.coupling = parse_contour_estimator(l.string_or("coupling", ""), "coupling");
    } catch (const Error& e) {
      l.fail_at("coupling", e.what());
    }
    const TomlTable g = l.table("contour");
    g.allow_only({"kp", "ki", "kd"});
    c.learning.gains_contour = PidGains{g.number("kp"), g.number("ki"), g.number("kd")};
  } else if (l.has("contour")) {
    l.fail_at("contour", "only a ccilc config has contour learning gains");
  }
  const TomlTable r = root.table("result");
  r.allow_only({"rms_x", "rms_y", "rms_contour", "baseline_rms_contour", "certificate"});
  c.rms_x = r.number("rms_x");
  c.rms_y = r.number("rms_y");
  c.rms_contour = r.number("rms_contour");
  c.baseline_rms_contour = r.number("baseline_rms_contour");
  const TomlTable cert = r.table("certificate");
  cert.allow_only({"x", "y", "coupled"});
  for (int a = 0; a < 2; ++a) {
    const TomlTable t = cert.table(Stage::axis_name(a));
    t.allow_only({"spectral_radius", "norm2", "freq_sup"});
    c.certificate[a] = {t.number("spectral_radius"), t.number("norm2"), t.number("freq_sup")};
  }
  if (cc != cert.has("coupled"))
    cert.fail_at("coupled", cc ? "missing: a ccilc config is certified by the joint iteration of "
                                 "both axes and the coupling"
                               : "only a ccilc config has a joint certificate");
  if (cc) {
    const TomlTable t = cert.table("coupled");
    t.allow_only({"spectral_radius", "norm2", "freq_sup"});
    c.coupled_certificate =
        AxisCertificate{t.number("spectral_radius"), t.number("norm2"), t.number("freq_sup")};
  }
  c.stage = stage_from_table(root.table("stage"));
  const TomlTable ff = root.table("feedforward");
  ff.allow_only({"source", "index", "grid", "x0_um", "dx_um", "nodes", "nodes_um", "rest_before",
                 "rest_after", "master_start_um", "master_end_um", "ts_s", "samples", "x", "y"});
  // Configs written before the limit's tables were exported have no source: their tables are
  // the tuned run's last.
  c.feedforward_source = ff.string_or("source", "iterations");
  if (c.feedforward_source != "limit" && c.feedforward_source != "iterations" &&
      c.feedforward_source != "trials")
    ff.fail_at("source", "expected \"limit\", \"iterations\" or \"trials\"");
  const std::string index = ff.string_or("index", "");
  const bool pd = c.learning.controller == ControllerKind::pdilc;
  if (index != (pd ? "master_position" : "time"))
    ff.fail_at("index", std::string("expected \"") + (pd ? "master_position" : "time") +
                            "\" for a " + to_string(c.learning.controller) + " config");
  c.feedforward[0] = ff.numbers("x");
  c.feedforward[1] = ff.numbers("y");
  // The declared table length must match both tables: a truncated or padded table is a
  // tampered (or hand-edited) config, and an exported table of the wrong length would shift the
  // feedforward against the trajectory.
  const auto require_length = [&](const char* key, long declared) {
    for (int a = 0; a < 2; ++a)
      if (static_cast<long>(c.feedforward[a].size()) != declared)
        ff.fail_at(key, std::string(key) + " = " + std::to_string(declared) + " but feedforward." +
                            Stage::axis_name(a) + " has " +
                            std::to_string(c.feedforward[a].size()) +
                            " entries: expected the same length");
  };
  if (pd) {
    c.grid.x0 = ff.number("x0_um");
    c.grid.dx = ff.number("dx_um");
    if (!(c.grid.dx > 0.0)) ff.fail_at("dx_um", "expected a position sampling distance > 0 [µm]");
    const long nodes = ff.integer<long>("nodes", 2, kMaxGridNodes);
    c.rest_before = ff.integer_or<std::size_t>("rest_before", 0, kMaxTrialSamples, 0);
    c.rest_after = ff.integer_or<std::size_t>("rest_after", 0, kMaxTrialSamples, 0);
    require_length("nodes", nodes + static_cast<long>(c.rest_before + c.rest_after));
    c.grid.nodes = static_cast<std::size_t>(nodes);
    const std::string grid = ff.string_or("grid", "uniform");
    if (grid != "uniform" && grid != "samples")
      ff.fail_at("grid", "expected \"uniform\" or \"samples\"");
    if (grid == "samples") {
      std::vector<double> positions = ff.numbers("nodes_um");
      if (static_cast<long>(positions.size()) != nodes)
        ff.fail_at("nodes_um", "nodes = " + std::to_string(nodes) + " but nodes_um has " +
                                   std::to_string(positions.size()) + " positions");
      try {
        c.grid = PositionGrid::from_nodes(std::move(positions));
      } catch (const Error& e) {
        ff.fail_at("nodes_um", e.what());
      }
    }
    // Configs written before the rests were learned in time have no master travel: pinned,
    // they need none (no rests), and their grid spans it (the uniform grid from the start).
    const bool pinned = c.learning.ends == PdilcEnds::pinned;
    const auto travel = [&](const char* key, double fallback) {
      if (pinned && !ff.has(key)) return fallback;
      if (!ff.has(key))
        ff.fail_at(key, std::string("expected the master's ") + (key[7] == 's' ? "start" : "end") +
                            " position [µm] with learning.ends = \"time\": the rests act by it");
      return ff.number(key);
    };
    c.master_start_um = travel("master_start_um", c.grid.node(0));
    c.master_end_um = travel("master_end_um", c.grid.node(c.grid.nodes - 1));
    if (c.learning.dx_um && std::abs(*c.learning.dx_um - c.grid.dx) > 1e-12 * c.grid.dx)
      ff.fail_at("dx_um", "the table's grid step differs from learning.dx_um = " +
                              toml_float(*c.learning.dx_um, "learning.dx_um"));
  } else {
    const double ts = ff.number("ts_s");
    if (std::abs(ts - c.stage.ts_s) > 1e-12 * c.stage.ts_s)
      ff.fail_at("ts_s", "the table's sample time differs from the stage's ts_s");
    const long samples = ff.integer<long>("samples", 2, kMaxTrialSamples);  // the trajectory's
    require_length("samples", samples);
  }
  try {
    c.validate();
  } catch (const Error& e) {
    fail(name, ": ", e.what());
  }
  return c;
}

PositionTable TunedConfig::table_view(int axis, std::size_t samples) const {
  PositionTable v{
      &grid, feedforward[axis].data(), rest_before, PositionTable::kNever, rest_before, rest_after};
  if (rest_after > 0) v.k_end = samples - rest_after;
  return v;
}

PositionTable TunedConfig::table_view(int axis, const std::vector<double>& master_ref) const {
  PositionTable v = table_view(axis, master_ref.size());
  if (rest_before + rest_after == 0 || master_ref.size() < 2) return v;
  std::size_t ks = 0, ke = 0;
  find_rests(master_ref, ks, ke);
  v.k_start = ks;
  if (rest_after > 0) v.k_end = ke;
  return v;
}

TunedConfig load_tuned_config(const std::string& path) {
  return parse_tuned_config(read_file(path), path);
}

TunedConfig make_tuned_config(const Stage& stage, const Trajectory& tr,
                              const LearningSettings& settings, const LearningSetup& setup,
                              const LearningRun& run) {
  require(setup.controller != ControllerKind::fb,
          "make_tuned_config: a feedback-only run has no learned feedforward");
  TunedConfig c;
  c.created = now_utc();
  c.trajectory = tr.name;
  c.trajectory_description = tr.description;
  c.stage = stage;
  c.stage.x.learning = setup.gains[0];
  c.stage.y.learning = setup.gains[1];
  c.learning = settings;
  c.learning.gains_x.reset();
  c.learning.gains_y.reset();
  // CCILC: the contour gains as resolved (the default is the mean of the axes'), so that the
  // config holds every number its learning ran with.
  if (setup.controller == ControllerKind::ccilc) {
    c.learning.gains_contour = setup.contour_gains;
    c.learning.coupling = setup.coupling;
    c.coupled_certificate = AxisCertificate{};  // filled by whoever certifies the run
  }
  if (setup.controller == ControllerKind::pdilc) {
    // A uniform grid records its step; the sample grid is its nodes (feedforward.nodes_um).
    if (!setup.grid.sample_grid()) c.learning.dx_um = setup.grid.dx;
    c.learning.ends = setup.ends;
    c.learning.index = setup.index;
    c.grid = setup.grid;
    c.rest_before = setup.rest_before;
    c.rest_after = setup.rest_after;
    c.master_start_um = setup.master_ref_positions.front();
    c.master_end_um = setup.master_ref_positions.back();
  }
  for (int a = 0; a < 2; ++a) c.feedforward[a] = run.learned[a];
  const auto& f = run.final_record();
  c.rms_x = f.rms_x;
  c.rms_y = f.rms_y;
  c.rms_contour = f.rms_contour;
  return c;
}

void use_limit_tables(TunedConfig& c, const Tables& learned, double rms_x, double rms_y,
                      double rms_contour) {
  for (int a = 0; a < 2; ++a)
    require(learned[a].size() == c.feedforward[a].size(), "use_limit_tables: axis ",
            Stage::axis_name(a), ": the limit's table has ", learned[a].size(),
            " entries, the config's ", c.feedforward[a].size());
  for (int a = 0; a < 2; ++a) c.feedforward[a] = learned[a];
  c.feedforward_source = "limit";
  c.rms_x = rms_x;
  c.rms_y = rms_y;
  c.rms_contour = rms_contour;
}

}  // namespace pdilc
