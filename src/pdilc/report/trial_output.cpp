#include "pdilc/report/trial_output.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pdilc/base/output_directory.hpp"
#include "pdilc/io/csv.hpp"
#include "pdilc/io/json_util.hpp"

namespace pdilc {
namespace {

std::string fixed(double v, int width, int precision) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%*.*f", width, precision, v);
  return buf;
}

bool shown(int it, int last) {
  if (it <= 5 || it == last) return true;
  for (int p = 10; p <= 100000; p *= 10)
    for (int m : {1, 2, 5})
      if (it == m * p) return true;
  return false;
}

}  // namespace

std::string format_history_table(const LearningRun& run) {
  std::ostringstream os;
  os << " iteration   RMS x [µm]   RMS y [µm]   RMS contour [µm]\n";
  const int last = run.history.back().iteration;
  for (const auto& r : run.history) {
    if (!shown(r.iteration, last)) continue;
    os << fixed(r.iteration, 10, 0) << fixed(r.rms_x, 13, 4) << fixed(r.rms_y, 13, 4)
       << (r.has_contour ? fixed(r.rms_contour, 19, 4) : std::string("                  -"))
       << "\n";
  }
  return os.str();
}

std::string format_estimators(const ContourRms& r) {
  std::ostringstream os;
  os << "contour error of the last trial, RMS [µm]: exact " << fixed(r.exact, 0, 4)
     << " | Koren linear (10)-(11) " << fixed(r.koren_linear, 0, 4) << " | Koren circular (12) "
     << fixed(r.koren_circular, 0, 4) << " | Yeh-Hsu vector (13)-(15) " << fixed(r.yeh_hsu, 0, 4);
  return os.str();
}

nlohmann::json run_to_json(const Stage& stage, const Trajectory& tr, const LearningSetup& setup,
                           const LearningRun& run, const ContourRms& est) {
  nlohmann::json j;
  j["stage"] = stage.name;
  j["trajectory"] = tr.name;
  j["trajectory_description"] = tr.description;
  j["controller"] = to_string(setup.controller);
  j["setup"] = setup.describe();
  if (time_indexed(setup.controller)) j["law"] = setup.law.to_string();
  if (setup.controller == ControllerKind::ccilc)
    j["coupling"] = {{"estimator", to_string(setup.coupling)},
                     {"contour_gains",
                      {{"kp", setup.contour_gains.kp},
                       {"ki", setup.contour_gains.ki},
                       {"kd", setup.contour_gains.kd}}}};
  j["status"] = run.status == RunStatus::completed ? "completed" : "diverged";
  if (!run.message.empty()) j["message"] = run.message;
  nlohmann::json its = nlohmann::json::array();
  for (const auto& r : run.history) {
    nlohmann::json e{{"iteration", r.iteration},
                     {"rms_x", finite_value(r.rms_x, "rms_x")},
                     {"rms_y", finite_value(r.rms_y, "rms_y")}};
    if (r.has_contour) e["rms_contour"] = finite_value(r.rms_contour, "rms_contour");
    its.push_back(e);
  }
  j["iterations"] = its;
  j["iterations_to_converge"] = optional_json(run.iterations_to_converge());
  j["contour_estimators"] = {{"exact", est.exact},
                             {"koren_linear", est.koren_linear},
                             {"koren_circular", est.koren_circular},
                             {"yeh_hsu", est.yeh_hsu}};
  j["units"] = "µm";
  return j;
}

void write_trial_csv(const std::string& path, const Trajectory& tr, const TrialTrace& t,
                     const ContourErrors* est, const std::string& comment) {
  const std::size_t n = tr.size();
  const std::vector<double> none(n, 0.0);
  const auto l = [&](const AxisTrace& a) -> const std::vector<double>* {
    return a.l.empty() ? &none : &a.l;
  };
  std::vector<std::string> header{"t",     "x_ref", "x",     "x_err", "x_u",       "x_learned",
                                  "y_ref", "y",     "y_err", "y_u",   "y_learned", "contour"};
  std::vector<const std::vector<double>*> cols{&tr.t,  &t.x.r, &t.x.y, &t.x.e, &t.x.u, l(t.x),
                                               &t.y.r, &t.y.y, &t.y.e, &t.y.u, l(t.y), &t.contour};
  if (!t.x.ym.empty() || !t.y.ym.empty()) {
    // What the controller measured (the measurement model's noise and resolution).
    header.insert(header.end(), {"x_measured", "y_measured"});
    cols.insert(cols.end(), {t.x.ym.empty() ? &t.x.y : &t.x.ym, t.y.ym.empty() ? &t.y.y : &t.y.ym});
  }
  if (est) {
    header.insert(header.end(),
                  {"contour_koren_linear", "contour_koren_circular", "contour_yeh_hsu"});
    cols.insert(cols.end(), {&est->koren_linear, &est->koren_circular, &est->yeh_hsu});
  }
  write_csv(path, header, cols,
            comment +
                "\nunits: t [s]; positions, errors and contour errors [µm]; u and learned "
                "signals [input units] (serial architecture: learned signals [µm] added to the "
                "reference)");
}

void write_run_outputs(const std::string& out_dir, const Stage& stage, const Trajectory& tr,
                       const LearningSetup& setup, const LearningRun& run) {
  OutputDirectory out(out_dir);  // written whole or not at all
  const std::string& dir = out.staging();
  const std::string what =
      "pdilc " + setup.describe() + "; stage " + stage.name + "; trajectory " + tr.name;
  if (!run.first.x.y.empty())
    write_trial_csv(dir + "/trial_first.csv", tr, run.first, nullptr,
                    what + "\niteration 0 (feedback only)");
  write_trial_csv(dir + "/trial_last.csv", tr, run.last, nullptr,
                  what + "\niteration " + std::to_string(run.history.back().iteration));
  std::vector<double> it, rx, ry, rc;
  for (const auto& r : run.history) {
    it.push_back(r.iteration);
    rx.push_back(r.rms_x);
    ry.push_back(r.rms_y);
    rc.push_back(r.has_contour ? r.rms_contour : 0.0);
  }
  write_csv(dir + "/history.csv", {"iteration", "rms_x", "rms_y", "rms_contour"},
            {&it, &rx, &ry, &rc}, what + "\nunits: µm (rms_contour 0 where it was not computed)");
  for (int a = 0; a < 2 && setup.controller != ControllerKind::fb; ++a) {
    const std::string axis = Stage::axis_name(a);
    std::vector<double> index;
    std::string index_name;
    if (time_indexed(setup.controller)) {
      index = tr.t;
      index_name = "t";
    } else {
      for (std::size_t i = 0; i < setup.grid.nodes; ++i) index.push_back(setup.grid.node(i));
      index_name = std::string("master_") + Stage::axis_name(setup.master);
    }
    write_csv(
        dir + "/learned_" + axis + ".csv", {index_name, "learned"}, {&index, &run.learned[a]},
        what + "\nlearned signal of axis " + axis + " applied in the last trial; index " +
            (time_indexed(setup.controller) ? "t [s]"
                                            : "master position [µm], zero-order hold per cell"));
  }
  out.commit();
}

}  // namespace pdilc
