#include "pdilc/export/learning_log.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "pdilc/base/error.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/io/csv.hpp"
#include "pdilc/io/gnuplot.hpp"

namespace pdilc {
namespace {

const std::vector<std::string>& header() {
  static const std::vector<std::string> h{
      "trial",      "accepted",       "rms_x_um",
      "rms_y_um",   "rms_contour_um", "predicted_contour_um",
      "table_peak", "table_change",   "next_predicted_contour_um"};
  return h;
}

}  // namespace

std::string learning_log_path(const std::string& next_config) {
  const std::filesystem::path dir = std::filesystem::path(next_config).parent_path();
  return (dir / "learning_log.csv").string();
}

std::vector<LearningLogRow> read_learning_log(const std::string& path) {
  std::vector<LearningLogRow> log;
  if (!std::filesystem::exists(path)) return log;
  const CsvColumns csv = read_numeric_csv(path, header());
  for (std::size_t i = 0; i < csv.rows(); ++i) {
    const auto col = [&](int j) { return csv.columns[j][i]; };
    const std::string at = path + ":" + std::to_string(csv.lines[i]) + ": column ";
    LearningLogRow r;
    r.trial = static_cast<int>(col(0));
    require(col(0) == static_cast<double>(i + 1), at, "trial: ", col(0), ": expected ", i + 1,
            " (the trials in order)");
    require(col(1) == 0.0 || col(1) == 1.0, at, "accepted: ", col(1), ": expected 0 or 1");
    r.accepted = col(1) == 1.0;
    r.rms_x = col(2), r.rms_y = col(3), r.rms_contour = col(4), r.predicted_contour = col(5);
    r.table_peak = col(6), r.table_change = col(7), r.next_predicted_contour = col(8);
    for (int j = 2; j < 9; ++j)
      require(col(j) >= 0.0, at, header()[j], ": ", col(j), ": expected a value >= 0");
    log.push_back(r);
  }
  return log;
}

void append_learning_log(const std::string& path, LearningLogRow row) {
  std::vector<LearningLogRow> log = read_learning_log(path);
  row.trial = static_cast<int>(log.size()) + 1;
  log.push_back(row);
  std::vector<std::vector<double>> c(header().size());
  for (const auto& r : log) {
    const double v[] = {static_cast<double>(r.trial),
                        r.accepted ? 1.0 : 0.0,
                        r.rms_x,
                        r.rms_y,
                        r.rms_contour,
                        r.predicted_contour,
                        r.table_peak,
                        r.table_change,
                        r.next_predicted_contour};
    for (std::size_t j = 0; j < c.size(); ++j) c[j].push_back(v[j]);
  }
  std::vector<const std::vector<double>*> cols;
  for (const auto& v : c) cols.push_back(&v);
  write_csv(path, header(), cols,
            "pdilc learn: one row per measured trial (accepted 0: the update was refused).\n"
            "RMS values in µm; table_peak and table_change in the table's units (input units,\n"
            "or µm of reference offset for the serial architecture).");
}

const LearningLogRow* last_accepted(const std::vector<LearningLogRow>& log) {
  for (auto it = log.rbegin(); it != log.rend(); ++it)
    if (it->accepted) return &*it;
  return nullptr;
}

const LearningLogRow* last_feedback_only(const std::vector<LearningLogRow>& log) {
  for (auto it = log.rbegin(); it != log.rend(); ++it)
    if (it->table_peak == 0.0) return &*it;
  return nullptr;
}

std::string format_learning_log(const std::vector<LearningLogRow>& log) {
  std::ostringstream os;
  os << "trial  status    RMS x [µm]  RMS y [µm]  contour [µm]  model [µm]  table change\n";
  for (const auto& r : log)
    os << format_number("%5.0f", r.trial) << "  " << (r.accepted ? "accepted" : "refused ")
       << format_number("  %10.4f", r.rms_x) << format_number("  %10.4f", r.rms_y)
       << format_number("  %12.4f", r.rms_contour) << format_number("  %10.4f", r.predicted_contour)
       << format_number("  %12.4g", r.table_change) << "\n";
  return os.str();
}

void plot_learning_log(const std::vector<LearningLogRow>& log, const std::string& path) {
  require(!log.empty(), "learning log: no trials to plot");
  PlotSpec spec;
  spec.title = "Learning on the machine";
  spec.xlabel = "trial";
  spec.ylabel = "contour error RMS [um]";
  spec.logy = true;
  PlotSeries measured, model;
  measured.title = "measured";
  measured.style = "linespoints lw 2 pt 7";
  model.title = "model prediction for the table applied";
  model.style = "linespoints lw 1 dt 2 pt 6";
  for (const auto& r : log) {
    // A log axis cannot show 0: a perfect trial is drawn at 1 pm.
    measured.x.push_back(r.trial), measured.y.push_back(std::max(r.rms_contour, 1e-6));
    model.x.push_back(r.trial), model.y.push_back(std::max(r.predicted_contour, 1e-6));
  }
  spec.series = {measured, model};
  plot_to_file(spec, path);
}

}  // namespace pdilc
