// pdilc as an installed library: `cmake --install` into a staged prefix; the embedding example
// (examples/embed, its own CMake project with find_package(pdilc)) configured and built from a
// copy outside the source tree against that prefix, and its number checked against the CLI's;
// the installed prefix moved elsewhere and run with the source and build trees hidden (a private
// mount namespace with an empty tmpfs over each), so that nothing reads the checkout at run time;
// and the Debian package that `cpack -G DEB` makes, with its files and dependencies.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/cli_runner.hpp"

namespace fs = std::filesystem;
using pdilc::test::slurp;

namespace {

int sh(const std::string& cmd) {
  const int raw = std::system(cmd.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

// A fresh directory under /tmp: outside the source tree.
std::string temp_dir(const std::string& name) {
  std::string templ = "/tmp/pdilc_" + name + "_XXXXXX";
  REQUIRE(::mkdtemp(templ.data()) != nullptr);
  return templ;
}

// The build tree installed into a fresh prefix, once per test process; removed at exit.
struct StagedPrefix {
  std::string path = temp_dir("prefix");
  StagedPrefix() {
    const std::string log = path + "/../" + fs::path(path).filename().string() + ".log";
    const int rc = sh("cmake --install " + std::string(PDILC_BINARY_DIR) + " --prefix " + path +
                      " >" + log + " 2>&1");
    INFO(slurp(log));
    std::remove(log.c_str());
    REQUIRE(rc == 0);
  }
  ~StagedPrefix() { fs::remove_all(path); }
};

const std::string& staged_prefix() {
  static const StagedPrefix prefix;
  return prefix.path;
}

double final_rms(const std::string& out, const std::string& key = "final rms_contour_um = ") {
  const auto at = out.find(key);
  REQUIRE(at != std::string::npos);
  return std::stod(out.substr(at + key.size()));
}

}  // namespace

TEST_CASE(
    "cmake --install stages libraries, headers, the executable, data and the package "
    "configuration",
    "[package]") {
  const std::string p = staged_prefix();
  for (const char* f :
       {"bin/pdilc", "include/pdilc/pdilc.hpp", "include/pdilc/sim/closed_loop.hpp",
        "include/pdilc/plants/stage.hpp", "include/pdilc/tuning/tune.hpp", "lib/libpdilc_sim.a",
        "lib/libpdilc_identification.a", "lib/cmake/pdilc/pdilcConfig.cmake",
        "lib/cmake/pdilc/pdilcConfigVersion.cmake", "lib/cmake/pdilc/pdilcTargets.cmake",
        "share/pdilc/paper_stage.toml", "share/pdilc/logs/paper_x_step.csv",
        "share/pdilc/logs/paper_y_step.csv"}) {
    INFO(f);
    CHECK(fs::exists(p + "/" + f));
  }
  // Headers only: no sources, no build-tree paths in the exported targets.
  CHECK(!fs::exists(p + "/include/pdilc/sim/closed_loop.cpp"));
  // No installed header needs a library a layer links privately (a consumer of the simulation
  // does not get SUNDIALS', Ceres' or NLopt's headers): detail/ headers stay in the tree.
  CHECK(!fs::exists(p + "/include/pdilc/sim/detail"));
  for (const auto& e : fs::recursive_directory_iterator(p + "/include/pdilc")) {
    if (!e.is_regular_file()) continue;
    const std::string text = slurp(e.path().string());
    INFO(e.path().string());
    for (const char* private_header : {"<cvode/", "<sundials/", "<nvector/", "<ceres/", "<nlopt"})
      CHECK(text.find(std::string("#include ") + private_header) == std::string::npos);
  }
  const std::string targets = slurp(p + "/lib/cmake/pdilc/pdilcTargets.cmake");
  CHECK(targets.find(PDILC_SOURCE_DIR) == std::string::npos);
  CHECK(targets.find("pdilc::sim") != std::string::npos);
}

TEST_CASE("the embedding example builds against the installed package and matches the CLI",
          "[package]") {
  const std::string p = staged_prefix();
  const std::string src = temp_dir("embed");
  fs::copy(std::string(PDILC_SOURCE_DIR) + "/examples/embed", src,
           fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  const std::string log = src + "/build.log";
  const int rc = sh("cmake -S " + src + " -B " + src + "/build -DCMAKE_BUILD_TYPE=Release " +
                    "-DCMAKE_PREFIX_PATH=" + p + " >" + log + " 2>&1 && cmake --build " + src +
                    "/build >>" + log + " 2>&1");
  INFO(slurp(log));
  REQUIRE(rc == 0);
  REQUIRE(sh(src + "/build/embed_pdilc >" + src + "/out.txt 2>&1") == 0);
  const double embedded = final_rms(slurp(src + "/out.txt"));

  const auto cli = pdilc::test::run_cli("simulate --controller pdilc --iterations 50 --json");
  REQUIRE(cli.status == 0);
  const auto j = nlohmann::json::parse(cli.out);
  const double from_cli = j["iterations"].back()["rms_contour"].get<double>();
  CHECK(embedded == Approx(from_cli).epsilon(1e-12));
  CHECK(embedded > 0.0);
  // The learning limit of the same PDILC with the low-pass Q, against `pdilc analyze`'s.
  const double limit = final_rms(slurp(src + "/out.txt"), "limit rms_contour_um = ");
  const auto a = pdilc::test::run_cli(
      "analyze --trajectory triangle --controller pdilc --q lowpass:2:1 --json");
  REQUIRE(a.status == 0);
  const auto ja = nlohmann::json::parse(a.out);
  CHECK(ja["limit"]["reached"].get<bool>());
  CHECK(limit == Approx(ja["limit"]["rms_contour"].get<double>()).epsilon(1e-8));
  fs::remove_all(src);
}

TEST_CASE("an installed pdilc runs from a moved prefix with the checkout hidden", "[package]") {
  const std::string moved = temp_dir("moved");
  REQUIRE(sh("cp -a " + staged_prefix() + "/. " + moved) == 0);
  const std::string work = temp_dir("work");
  // Inside a private mount namespace the source tree (and with it the build tree under it, and
  // the original prefix) is an empty directory.
  // Hidden: the build tree first (it may lie inside the source tree), then the source tree and
  // the original staged prefix.
  std::string hide;
  for (const std::string& d :
       {std::string(PDILC_BINARY_DIR), std::string(PDILC_SOURCE_DIR), staged_prefix()})
    hide += "mount -t tmpfs none '" + d + "' && ";
  hide += "test ! -e '" + std::string(PDILC_SOURCE_DIR) + "/CMakeLists.txt'";
  const bool can_hide = sh("unshare --mount sh -c \"" + hide + "\" >/dev/null 2>&1") == 0;
  if (!can_hide) {
    // No mount namespace on this machine: at least no path of the checkout is compiled into the
    // installed executable, and it runs from elsewhere.
    WARN("unshare --mount is not permitted here: checking the binary for source paths instead");
    CHECK(sh("grep -q -F '" + std::string(PDILC_SOURCE_DIR) + "' " + moved + "/bin/pdilc") != 0);
  }
  const auto run = [&](const std::string& args) {
    const std::string out = work + "/out.txt";
    const std::string cmd = "cd " + work + " && " + moved + "/bin/pdilc " + args;
    const int rc =
        can_hide ? sh("unshare --mount sh -c \"" + hide + " && " + cmd + "\" >" + out + " 2>&1")
                 : sh("sh -c \"" + cmd + "\" >" + out + " 2>&1");
    INFO(args << ":\n" << slurp(out));
    CHECK(rc == 0);
    return slurp(out);
  };
  CHECK_THAT(run("simulate --controller pdilc --iterations 5"),
             Catch::Contains("rms_contour") || Catch::Contains("contour"));
  run("analyze --q forget:0.9");
  CHECK_THAT(run("reproduce --iterations 5 --no-figures"), Catch::Contains("parabola"));
  run("identify " + moved + "/share/pdilc/logs/paper_y_step.csv --num-order 1 --den-order 2");
  run("demo --out " + work + "/demo --iterations 10 --tune-max-evals 20 --tune-max-time 10");
  CHECK(fs::exists(work + "/demo/report.md"));
  CHECK(fs::exists(work + "/demo/export"));
  fs::remove_all(work);
  fs::remove_all(moved);
}

TEST_CASE("cpack makes a Debian package with the files and the dependencies the README lists",
          "[package]") {
  const std::string dir = temp_dir("deb");
  const std::string log = dir + "/cpack.log";
  const int rc = sh("cd " + dir + " && cpack -G DEB --config " + std::string(PDILC_BINARY_DIR) +
                    "/CPackConfig.cmake -B " + dir + " >" + log + " 2>&1");
  INFO(slurp(log));
  REQUIRE(rc == 0);
  std::string deb;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".deb") deb = e.path();
  REQUIRE(!deb.empty());
  REQUIRE(sh("dpkg-deb --field " + deb + " Depends >" + dir + "/depends.txt") == 0);
  const std::string depends = slurp(dir + "/depends.txt");
  for (const char* pkg : {"libeigen3-dev", "libsundials-dev", "libceres-dev", "libnlopt-cxx-dev",
                          "libtoml11-dev", "nlohmann-json3-dev", "libspectra-dev"}) {
    INFO(pkg);
    CHECK(depends.find(pkg) != std::string::npos);
  }
  REQUIRE(sh("dpkg-deb --contents " + deb + " >" + dir + "/contents.txt") == 0);
  const std::string contents = slurp(dir + "/contents.txt");
  for (const char* f :
       {"./usr/bin/pdilc", "./usr/include/pdilc/pdilc.hpp",
        "./usr/lib/cmake/pdilc/pdilcConfig.cmake", "./usr/share/pdilc/paper_stage.toml"}) {
    INFO(f);
    CHECK(contents.find(f) != std::string::npos);
  }
  fs::remove_all(dir);
}
