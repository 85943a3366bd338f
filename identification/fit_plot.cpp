#include "identification/fit_plot.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pdilc/atomic_file.hpp"
#include "pdilc/error.hpp"

namespace pdilc::ident {
namespace {

std::string gnuplot_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string extension(const std::string& path) {
  const auto ext = std::filesystem::path(path).extension().string();
  std::string lower;
  for (char c : ext) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower;
}

}  // namespace

void plot_fit(const IoLog& log, const FitReport& r, const std::string& path) {
  const std::string ext = extension(path);
  std::string terminal;
  if (ext == ".png")
    terminal = "pngcairo size 1100,750 noenhanced font 'Sans,10'";
  else if (ext == ".svg")
    terminal = "svg size 1100,750 noenhanced font 'Sans,10'";
  else
    fail("--plot ", path, ": expected a file name ending in .png or .svg");
  require(r.fitted.size() == log.size(), "--plot: the report has no fitted output for this log");
  const std::filesystem::path target(path);
  if (target.has_parent_path()) make_directories(target.parent_path().string());
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + ext;

  std::ostringstream cmd;
  cmd.precision(10);
  cmd << "set terminal " << terminal << "\n";
  cmd << "set output " << gnuplot_quoted(tmp) << "\n";
  cmd << "$d << EOD\n";
  for (size_t k = 0; k < log.size(); ++k)
    cmd << log.t[k] << " " << log.y[k] << " " << r.fitted[k] << " " << (log.y[k] - r.fitted[k])
        << " " << log.u[k] << "\n";
  cmd << "EOD\n";
  std::ostringstream title;
  title.precision(5);
  title << "pdilc identify: " << log.name << "  (m = " << r.orders.num_order
        << ", n = " << r.orders.den_order << ", delay " << r.delay_s << " s, fit " << r.fit_percent
        << " %, " << status_name(r.status) << ")";
  cmd << "set multiplot layout 3,1 title " << gnuplot_quoted(title.str()) << "\n";
  cmd << "set grid\nset key top right\nset lmargin 12\n";
  cmd << "set ylabel 'output y [um]'\nunset xlabel\n";
  cmd << "plot $d using 1:2 with lines lw 1 lc rgb '#9ab0d0' title 'measured', "
         "$d using 1:3 with lines lw 2 lc rgb '#c03020' title 'fitted model'\n";
  cmd << "set ylabel 'residual [um]'\n";
  cmd << "plot $d using 1:4 with lines lw 1 lc rgb '#404040' title 'y - fitted'\n";
  cmd << "set ylabel 'input u'\nset xlabel 'time [s]'\nset offsets 0, 0, graph 0.1, graph 0.1\n";
  cmd << "plot $d using 1:5 with steps lw 1 lc rgb '#207020' title 'input'\n";
  cmd << "unset multiplot\nset output\n";

  // gnuplot's own messages go to a log file, quoted in the error if it fails (never to stdout,
  // which may carry --json).
  const std::string gp_log = (std::filesystem::temp_directory_path() /
                              ("pdilc-gnuplot-" + std::to_string(::getpid()) + ".log"))
                                 .string();
  FILE* gp = ::popen(("gnuplot 2>" + gp_log).c_str(), "w");
  require(gp != nullptr, "--plot ", path,
          ": cannot start gnuplot (is package gnuplot-nox installed?)");
  const std::string text = cmd.str();
  const size_t written = std::fwrite(text.data(), 1, text.size(), gp);
  const int status = ::pclose(gp);
  const bool ok =
      written == text.size() && status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  std::error_code ec;
  std::string first_message;
  if (!ok) {
    std::ifstream is(gp_log);
    std::string line;
    while (std::getline(is, line) && first_message.empty())
      if (line.find_first_not_of(" \t^") != std::string::npos) first_message = line;
  }
  std::filesystem::remove(gp_log, ec);
  if (!ok) {
    std::filesystem::remove(tmp, ec);
    fail("--plot ", path, ": gnuplot failed (exit status ",
         (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1,
         first_message.empty() ? "" : ": ", first_message, "; is package gnuplot-nox installed?)");
  }
  require(std::filesystem::exists(tmp) && std::filesystem::file_size(tmp) > 0, "--plot ", path,
          ": gnuplot wrote no output");
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    fail("--plot ", path, ": cannot move the plot into place");
  }
}

}  // namespace pdilc::ident
