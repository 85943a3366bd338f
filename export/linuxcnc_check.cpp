#include "pdilc/export/linuxcnc_check.hpp"

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/export/linuxcnc_names.hpp"
#include "pdilc/export/tuned_trial.hpp"
#include "pdilc/io/json_util.hpp"

namespace pdilc {
namespace {

SignalComparison compare(const std::string& name, const std::vector<double>& hal,
                         const std::vector<double>& ref) {
  SignalComparison s;
  s.name = name;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const double d = std::abs(hal[k] - ref[k]);
    if (d > s.max_abs_diff || !std::isfinite(d)) {
      s.max_abs_diff = std::isfinite(d) ? d : 1e300;
      s.worst_sample = k;
    }
    s.peak = std::max(s.peak, std::abs(ref[k]));
  }
  s.rel_diff = s.peak > 0.0 ? s.max_abs_diff / s.peak : (s.max_abs_diff > 0.0 ? 1.0 : 0.0);
  return s;
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

// The last line of `log` written by run.sh itself ("run.sh: ..."), else its last line.
std::string reason_in(const std::string& log) {
  std::istringstream is(log);
  std::string line, last, own;
  while (std::getline(is, line)) {
    if (line.empty()) continue;
    last = line;
    if (line.rfind("run.sh: ", 0) == 0) own = line;
  }
  return own.empty() ? last : own;
}

}  // namespace

HalRecord read_hal_record(const std::string& path, std::size_t samples) {
  std::istringstream is(read_file(path));
  HalRecord r;
  const double unscale = std::ldexp(1.0, -linuxcnc::kRecordScaleExponent);
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(is, line)) {
    ++lineno;
    // strtod, not >>: halsampler prints a NaN as "nan", which must be named, not misread.
    std::istringstream ls(line);
    std::string tok[5], extra;
    long k = -1;
    double v[4];
    bool ok =
        static_cast<bool>(ls >> tok[0] >> tok[1] >> tok[2] >> tok[3] >> tok[4]) && !(ls >> extra);
    if (ok) {
      char* end = nullptr;
      k = std::strtol(tok[0].c_str(), &end, 10);
      ok = *end == '\0';
      for (int i = 0; i < 4 && ok; ++i) {
        v[i] = std::strtod(tok[i + 1].c_str(), &end);
        ok = *end == '\0';
      }
    }
    if (!ok)
      fail(path, ":", lineno, ": expected \"k pos_x pos_y u_x u_y\" (halsampler -t, 4 floats)");
    require(k == static_cast<long>(r.size()), path, ":", lineno, ": sample ", k, ": expected ",
            r.size(), " (the sampler lost or reordered periods)");
    for (int i = 0; i < 4; ++i)
      require(std::isfinite(v[i]), path, ":", lineno, ": column ", i + 2, ": not finite");
    for (int a = 0; a < 2; ++a) {
      r.pos[a].push_back(v[a] * unscale);  // exact: a power of two
      r.u[a].push_back(v[2 + a] * unscale);
    }
  }
  require(r.size() == samples, path, ": ", r.size(), " samples: expected ", samples,
          " (one per servo period of the trial)");
  return r;
}

LinuxcncCheck compare_hal_record(const TunedConfig& c, const Trajectory& tr, const HalRecord& rec,
                                 double um_per_unit) {
  const TrialTrace pd = run_tuned_trial(c, tr);
  const std::size_t n = tr.size();
  require(rec.size() == n, "HAL record: ", rec.size(), " samples, the trial has ", n);
  LinuxcncCheck chk;
  chk.samples = n;
  chk.servo_period_ns = static_cast<std::int64_t>(std::llround(c.stage.ts_s * 1e9));
  std::vector<double> y[2], e[2];
  for (int a = 0; a < 2; ++a) {
    const std::vector<double>& r = a == 0 ? tr.x : tr.y;
    y[a].resize(n), e[a].resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      y[a][k] = rec.pos[a][k] * um_per_unit;
      e[a][k] = r[k] - y[a][k];
    }
  }
  const AxisTrace* at[2] = {&pd.x, &pd.y};
  for (int a = 0; a < 2; ++a) {
    const std::string x = Stage::axis_name(a);
    chk.signals.push_back(compare("position " + x, y[a], at[a]->y));
    chk.signals.push_back(compare("error " + x, e[a], at[a]->e));
    chk.signals.push_back(compare("output " + x, rec.u[a], at[a]->u));
  }
  for (const auto& s : chk.signals) chk.max_rel_diff = std::max(chk.max_rel_diff, s.rel_diff);
  const ContourReference contour = make_contour_reference(tr);
  chk.hal_rms[0] = rms(e[0]);
  chk.hal_rms[1] = rms(e[1]);
  chk.hal_rms[2] = contour.exact_rms(y[0].data(), y[1].data());
  chk.pdilc_rms[0] = pd.rms_x;
  chk.pdilc_rms[1] = pd.rms_y;
  chk.pdilc_rms[2] = pd.rms_contour;
  for (int a = 0; a < 2; ++a)
    if (c.stage.axis(a).measurement.active())
      chk.notes.push_back(std::string("axis ") + Stage::axis_name(a) +
                          ": the stage's sensor model (noise, quantisation) is left out on both "
                          "sides: the simulated stage has an ideal sensor");
  if (c.integrator != "exact")
    chk.notes.push_back("the config was tuned with the " + c.integrator +
                        " integrator; both sides use the exact ZOH plant");
  return chk;
}

LinuxcncCheck check_linuxcnc(const TunedConfig& c, const std::string& out_dir, MachineUnits units,
                             const LinuxcncCheckOptions& o) {
  const std::string sim = out_dir + "/" + linuxcnc::kSimDir;
  const std::string script = sim + "/" + linuxcnc::kRunScript;
  const std::string log = sim + "/run.log";
  read_file(script);  // "...: cannot open file" if the export wrote no check
  const std::string cmd =
      "sh " + quoted(script) + (o.reset_hal ? " --reset" : "") + " >" + quoted(log) + " 2>&1";
  const int raw = std::system(cmd.c_str());
  const int status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  require(status == 0, script, " failed (exit status ", status, "): ", reason_in(read_file(log)));
  const Trajectory tr = tuned_config_trajectory(c);
  return compare_hal_record(c, tr, read_hal_record(sim + "/" + linuxcnc::kRecord, tr.size()),
                            um_per_unit(units));
}

std::string LinuxcncCheck::summary() const {
  std::ostringstream os;
  os << "closed-loop check in LinuxCNC's HAL: " << samples << " servo periods of "
     << servo_period_ns << " ns\n"
     << "                      RMS x [um]    RMS y [um]    RMS contour [um]\n";
  const auto row = [&](const char* label, const double* v) {
    os << label << format_number("%-14.9g", v[0]) << format_number("%-14.9g", v[1])
       << format_number("%.9g", v[2]) << "\n";
  };
  row("  LinuxCNC (halrun)   ", hal_rms);
  row("  pdilc (simulation)  ", pdilc_rms);
  os << "sample by sample, largest |LinuxCNC - pdilc| / peak |pdilc|:\n";
  for (const auto& s : signals)
    os << "  " << s.name << ": " << format_number("%.3g", s.rel_diff) << " (sample "
       << s.worst_sample << ")\n";
  os << "max_rel_diff " << format_number("%.3g", max_rel_diff) << ": "
     << (passed() ? "passed" : "FAILED") << " (tolerance " << format_number("%g", kTolerance)
     << ")\n";
  for (const auto& n : notes) os << "note: " << n << "\n";
  return os.str();
}

nlohmann::json LinuxcncCheck::to_json() const {
  const auto rmsj = [](const double* v) {
    return nlohmann::json{{"rms_x", v[0]}, {"rms_y", v[1]}, {"rms_contour", v[2]}};
  };
  nlohmann::json sig = nlohmann::json::object();
  for (const auto& s : signals)
    sig[s.name] = {{"rel_diff", s.rel_diff},
                   {"max_abs_diff", s.max_abs_diff},
                   {"peak", s.peak},
                   {"worst_sample", s.worst_sample}};
  nlohmann::json j = {{"hal", rmsj(hal_rms)},
                      {"pdilc", rmsj(pdilc_rms)},
                      {"max_rel_diff", max_rel_diff},
                      {"samples", samples},
                      {"unit", "um"},
                      {"servo_period_ns", servo_period_ns},
                      {"tolerance", kTolerance},
                      {"passed", passed()},
                      {"signals", sig},
                      {"notes", notes}};
  require_finite_json(j);
  return j;
}

}  // namespace pdilc
