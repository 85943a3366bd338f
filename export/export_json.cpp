#include "pdilc/export/export_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"

namespace pdilc {
namespace {

using Json = nlohmann::ordered_json;

// Throws if any number anywhere in `j` is not finite (nlohmann would print NaN as null).
void require_finite(const Json& j, const std::string& path) {
  if (j.is_number_float()) {
    require(std::isfinite(j.get<double>()), "export JSON: ", path,
            " is not finite; refusing to write it");
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      require_finite(it.value(), path + "." + it.key());
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      require_finite(j[i], path + "[" + std::to_string(i) + "]");
  }
}

const char* q_kind(QFilterSpec::Kind k) {
  switch (k) {
    case QFilterSpec::Kind::identity:
      return "identity";
    case QFilterSpec::Kind::forgetting:
      return "forgetting";
    case QFilterSpec::Kind::lowpass:
      return "lowpass";
  }
  return "?";
}

Json gains(const PidGains& g) { return Json{{"kp", g.kp}, {"ki", g.ki}, {"kd", g.kd}}; }

}  // namespace

Json export_json(const ExportedController& c) {
  const bool pd = c.position_indexed();
  const std::string unit = c.position_unit();
  Json j;
  j["schema"] = kExportSchema;
  j["schema_version"] = kExportSchemaVersion;
  j["generator"] = "pdilc export";
  j["source"] = {{"config", c.source},
                 {"kind", TunedConfig::kKind},
                 {"config_version", TunedConfig::kVersion},
                 {"created", c.created},
                 {"notes", c.notes}};
  j["stage"] = {{"name", c.stage_name}, {"description", c.stage_description}};
  j["scenario"] = {{"trajectory", c.trajectory},
                   {"description", c.trajectory_description},
                   {"integrator", c.integrator}};
  j["units"] = {
      {"position", unit},
      {"um_per_position_unit", c.um_per_unit},
      {"time", "s"},
      {"output", "input units"},
      {"feedforward", c.feedforward_unit()},
      {"conversion", "pdilc works in um and s; positions here are in " + unit + " (1 " + unit +
                         " = " + exact_number(c.um_per_unit, "um_per_unit") + " um), gains per " +
                         unit + " = gains per um * " + exact_number(c.um_per_unit, "um_per_unit") +
                         "; time and controller output units unchanged"}};
  j["sample_time_s"] = c.ts_s;
  j["servo_period_ns"] = c.servo_period_ns;

  Json pid;
  pid["form"] =
      "u(k) = Kp e(k) + Ki Ts sum_{i=0..k} e(i) + Kd (e(k) - e(k-1))/Ts + u_ff(k), e(k) = r(k) - "
      "y(k), e(-1) = 0, y(k) sampled before u(k) is applied";
  pid["linuxcnc_pid"] =
      "output = Pgain*error + Igain*errorI + Dgain*errorD, errorI += error*period, errorD = "
      "(error - previous error)/period, with Pgain = kp, Igain = ki, Dgain = kd, "
      "error-previous-target = false, FF0 = FF1 = FF2 = bias = deadband = 0";
  pid["gain_units"] = {{"kp", c.feedback_gain_unit('p')},
                       {"ki", c.feedback_gain_unit('i')},
                       {"kd", c.feedback_gain_unit('d')}};
  Json pid_axes;
  for (const ExportedAxis& a : c.axis) {
    Json ja = {{"joint", a.joint}};
    ja.update(gains(a.feedback));
    ja["u_limit"] = a.u_limit ? Json(*a.u_limit) : Json(nullptr);
    ja["delay_samples"] = a.delay_samples;
    pid_axes[a.name] = ja;
  }
  pid["axes"] = pid_axes;
  j["pid"] = pid;

  Json l;
  l["controller"] = to_string(c.controller);
  l["architecture"] = to_string(c.architecture);
  l["feedforward_entry"] = c.feedforward_entry();
  l["q"] = c.q.to_string();
  l["q_filter"] = {{"kind", q_kind(c.q.kind)},
                   {"forgetting", c.q.forgetting},
                   {"order", c.q.order},
                   {"cutoff_hz", c.q.cutoff_hz}};
  l["lead"] = c.lead;
  l["iterations"] = c.iterations;
  l["master"] = Stage::axis_name(c.master);
  const bool len = c.step_is_length();
  l["step"] = {{"value", c.step},
               {"unit", len ? unit : std::string("s")},
               {"meaning", len ? "dx: spacing of the master-position grid"
                               : (pd ? "Ts: one node per reference sample (the sample grid)"
                                     : "Ts: the sample period (time-indexed grid)")}};
  l["law"] =
      "v(i) = l_j(i) + a e_j(i+m) + b e_j(i+m-1), l_{j+1} = Q v (eq. (20)); a = kp + h ki/2 + "
      "kd/h, b = h ki/2 - kd/h, h = step, m = lead";
  l["gain_units"] = {{"kp", c.learning_gain_unit('p')},
                     {"ki", c.learning_gain_unit('i')},
                     {"kd", c.learning_gain_unit('d')},
                     {"a_b", c.learning_gain_unit('a')}};
  Json l_axes;
  for (const ExportedAxis& a : c.axis) {
    Json ja = gains(a.learning);
    ja["a"] = a.coeffs.a;
    ja["b"] = a.coeffs.b;
    l_axes[a.name] = ja;
  }
  l["axes"] = l_axes;
  if (c.contour_learning) {
    // CCILC: the contour term of eq. (C3), in the axes' gain units (the table was learned with
    // it; the controller plays the table).
    Json jc = gains(*c.contour_learning);
    jc["a"] = c.contour_coeffs.a;
    jc["b"] = c.contour_coeffs.b;
    jc["coupling"] = c.coupling;
    l["contour"] = jc;
  }
  j["learning"] = l;

  Json ff;
  ff["index"] = pd ? "master_position" : "time";
  ff["unit"] = c.feedforward_unit();
  ff["size"] = c.table_size;
  if (pd) {
    const std::string m = Stage::axis_name(c.master);
    ff["layout"] = {{"rest_before", c.rest_before},
                    {"nodes", c.grid_um.nodes},
                    {"rest_after", c.rest_after},
                    {"ends", to_string(c.ends)}};
    Json g = {{"kind", c.sample_grid() ? "samples" : "uniform"},
              {"x0", c.x0},
              {"dx", c.dx},
              {"nodes", c.grid_um.nodes},
              {"unit", unit},
              {"x0_um", c.grid_um.x0},
              {"dx_um", c.grid_um.dx}};
    if (c.sample_grid()) {
      g["positions"] = c.nodes;
      g["positions_um"] = c.grid_um.positions;
    }
    ff["grid"] = g;
    ff["arrival"] = {
        {"master", m},
        {"start", c.master_start},
        {"end", c.master_end},
        {"tolerance", c.rest_tol},
        {"unit", unit},
        {"start_um", c.master_start_um},
        {"end_um", c.master_end_um},
        {"tolerance_um", c.rest_tol_um},
        {"rule",
         "k = 0 in the first sample of the trial; the commanded master position x_cmd [um] = "
         "x_cmd [unit] * um_per_position_unit has left its start at k_start = the first k >= 1 "
         "with |x_cmd - start_um| > tolerance_um (rest_before = 0: k_start = 0), and has arrived "
         "at k_end = the first k > k_start with |x_cmd - end_um| <= tolerance_um (rest_after = "
         "0: never)"}};
    ff["rule"] =
        "entry(k, p) = min(k, rest_before - 1) while k < k_start; rest_before + nodes + min(k - "
        "k_end, rest_after - 1) from k_end on; else rest_before + cell(p), cell(p) = " +
        std::string(c.sample_grid()
                        ? "the last node of grid.positions_um <= p*um_per_position_unit, clamped "
                          "to [0, nodes-1]; value = (1 - w) table[entry] + w table[entry + 1], w = "
                          "clamp((p*um_per_position_unit - positions_um[c]) / (positions_um[c+1] "
                          "- positions_um[c]), 0, 1) (0 in the last cell: exactly the node's "
                          "value on a node)"
                        : "clamp(floor((p*um_per_position_unit - x0_um)/dx_um + 1e-9), 0, "
                          "nodes-1), value = table[entry]: a zero-order hold per cell [x_i, x_i + "
                          "dx), x_i = x0 + i dx") +
        "; the rests' entries are table[entry]; p is the lookup position [" + unit + "]";
    ff["slave_index"] = to_string(c.index);
    Json lp;
    for (const ExportedAxis& a : c.axis) lp[a.name] = c.at_commanded(a) ? "commanded" : "measured";
    ff["lookup_position"] = lp;
  } else {
    ff["ts_s"] = c.ts_s;
    ff["t0_s"] = 0.0;
    ff["rule"] =
        "value(k) = table[clamp(k, 0, size-1)] at sample k, t = k Ts from the start of the "
        "trajectory";
  }
  ff["tables"] = {{"x", c.axis[0].feedforward}, {"y", c.axis[1].feedforward}};
  j["feedforward"] = ff;

  Json cert;
  for (const ExportedAxis& a : c.axis)
    cert[a.name] = {{"spectral_radius", a.certificate.spectral_radius},
                    {"norm2", a.certificate.norm2},
                    {"freq_sup", a.certificate.freq_sup}};
  // CCILC: the joint iteration of both axes and the coupling, the one that certifies it.
  if (c.coupled_certificate)
    cert["coupled"] = {{"spectral_radius", c.coupled_certificate->spectral_radius},
                       {"norm2", c.coupled_certificate->norm2},
                       {"freq_sup", c.coupled_certificate->freq_sup}};
  j["certificate"] = cert;
  j["result"] = {{"unit", unit},
                 {"rms_x", c.axis[0].rms_error},
                 {"rms_y", c.axis[1].rms_error},
                 {"rms_contour", c.rms_contour},
                 {"baseline_rms_contour", c.baseline_rms_contour}};
  require_finite(j, "$");
  return j;
}

std::string export_json_text(const ExportedController& c) { return export_json(c).dump(2) + "\n"; }

}  // namespace pdilc
