// `pdilc demo` end to end on a small budget (the README's first command runs the full one):
// the report, its figures and the export are written, and no number in them is NaN or inf.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "../cli_runner.hpp"

namespace fs = std::filesystem;

TEST_CASE("pdilc demo writes a whole report with finite numbers", "[cli][demo]") {
  const std::string dir = pdilc::test::scratch_dir("demo") + "/report";
  const auto r = pdilc::test::run_cli("demo --out " + dir +
                                      " --iterations 20 --tune-max-evals 40 --tune-max-time 20 "
                                      "--compare-max-evals 40 --compare-max-time 20");
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  REQUIRE(fs::exists(dir + "/report.md"));
  const std::string md = pdilc::test::slurp(dir + "/report.md");
  for (const char* section : {"## 1. Identification", "## 2.", "## 3.",
                              "## 4. The learning laws compared", "## 5. Export"}) {
    INFO(section);
    CHECK(md.find(section) != std::string::npos);
  }
  // Every file of the report: no NaN or inf as a number, no temporary left behind.
  std::size_t files = 0, figures = 0;
  const std::regex bad(R"((^|[^A-Za-z_])(nan|-?inf)([^A-Za-z_]|$))", std::regex::icase);
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    ++files;
    const std::string name = e.path().filename().string();
    INFO(e.path());
    CHECK(name.find(".tmp") == std::string::npos);
    if (e.path().extension() == ".png") {
      ++figures;
      CHECK(fs::file_size(e.path()) > 1000);
      continue;
    }
    std::ifstream is(e.path());
    std::string line;
    int lineno = 0;
    const bool c_source = e.path().extension() == ".h" || e.path().extension() == ".comp";
    while (std::getline(is, line)) {
      ++lineno;
      std::string code = line;
      if (c_source) {  // words in comments are prose ("below the grid (or NaN)")
        code = std::regex_replace(code, std::regex(R"(/\*.*?\*/)"), "");
        code = code.substr(0, std::min(code.find("/*"), code.find("//")));
      }
      if (std::regex_search(code, bad)) FAIL_CHECK(name << ":" << lineno << ": " << line);
    }
  }
  CHECK(files > 10);
  CHECK(figures >= 3);
  CHECK(fs::exists(dir + "/export"));
  CHECK(fs::exists(dir + "/compare/compare_contour_rms.png"));
  CHECK(md.find("| ccilc | ") != std::string::npos);
  fs::remove_all(fs::path(dir).parent_path());
}
