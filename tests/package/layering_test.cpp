// The layering is enforced by the build: a layer's sources are compiled with the include
// directories of the layers it links and no others, so a header of a layer above (a back-edge)
// cannot be found. Checked with the very compile command CMake uses for one source of each layer
// (compile_commands.json), on a probe file that includes one header.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/cli_runner.hpp"

namespace {

// The compile command of the first source file under `dir`, with the source and the output
// replaced by a syntax check of a probe that includes `header`. Returns the compiler's status.
int compile_probe(const std::string& dir, const std::string& header, std::string& log) {
  std::ifstream is(std::string(PDILC_BINARY_DIR) + "/compile_commands.json");
  REQUIRE(is.good());
  const auto db = nlohmann::json::parse(is);
  const std::string prefix = std::string(PDILC_SOURCE_DIR) + "/" + dir + "/";
  std::string command, file;
  for (const auto& e : db) {
    const std::string f = e["file"].get<std::string>();
    if (f.rfind(prefix, 0) == 0 && f.find('/', prefix.size()) == std::string::npos) {
      command = e["command"].get<std::string>();
      file = f;
      break;
    }
  }
  REQUIRE(!command.empty());
  const std::string probe =
      std::string(PDILC_BINARY_DIR) + "/layer_probe_" + std::to_string(::getpid()) + ".cpp";
  pdilc::test::write_text(probe, "#include \"" + header + "\"\nint main() { return 0; }\n");
  // Drop "-o OBJECT" and the source; compile the probe instead, syntax only.
  const auto o = command.find(" -o ");
  REQUIRE(o != std::string::npos);
  const auto o_end = command.find(' ', o + 4);
  command.erase(o, o_end - o);
  const auto c = command.find(" -c " + file);
  REQUIRE(c != std::string::npos);
  command.replace(c, 4 + file.size(), " -fsyntax-only " + probe);
  const std::string out = probe + ".log";
  const int raw = std::system(
      ("cd " + std::string(PDILC_BINARY_DIR) + " && " + command + " >" + out + " 2>&1").c_str());
  log = pdilc::test::slurp(out);
  std::remove(probe.c_str());
  std::remove(out.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

}  // namespace

TEST_CASE("a layer sees the layers below it and not those above", "[package][layers]") {
  struct Probe {
    const char* layer_dir;
    const char* header;
    bool visible;
  };
  const Probe probes[] = {
      {"src/pdilc/learning", "pdilc/sim/closed_loop.hpp", true},
      {"src/pdilc/learning", "pdilc/geometry/contour_error.hpp", true},
      {"src/pdilc/sim", "pdilc/plants/stage.hpp", true},
      {"src/pdilc/sim", "pdilc/learning/trial.hpp", false},
      {"src/pdilc/geometry", "pdilc/sim/closed_loop.hpp", false},
      {"src/pdilc/io", "pdilc/plants/stage.hpp", false},
      {"src/pdilc/base", "pdilc/io/csv.hpp", false},
      {"src/pdilc/learning", "pdilc/analysis/convergence.hpp", false},
      {"src/pdilc/analysis", "pdilc/report/reproduce.hpp", false},
      {"identification", "pdilc/tuning/tune.hpp", false},
      {"tuning", "pdilc/export/export_files.hpp", false},
      {"tuning", "pdilc/identification/identify.hpp", false},
      {"compare", "pdilc/tuning/tune.hpp", true},
      {"tuning", "pdilc/compare/comparison.hpp", false},
      {"compare", "pdilc/export/export_files.hpp", false},
  };
  for (const auto& p : probes) {
    std::string log;
    INFO(p.layer_dir << " includes " << p.header);
    const int rc = compile_probe(p.layer_dir, p.header, log);
    INFO(log);
    if (p.visible) {
      CHECK(rc == 0);
    } else {
      CHECK(rc != 0);
      CHECK_THAT(log, Catch::Contains("No such file or directory"));
    }
  }
}
