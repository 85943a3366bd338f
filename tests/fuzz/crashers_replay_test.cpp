// Every input that ever crashed a fuzz harness (tests/fuzz/crashers/HARNESS/), replayed by the
// release suite, so that the fix stays guarded where clang and libFuzzer are absent: each must
// now give a clean error (or be accepted). And every seed of the corpora (tests/fuzz/seeds/)
// must be accepted, so that the fuzzers start from inputs that reach the readers' depths.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "harnesses.hpp"

namespace fs = std::filesystem;

namespace {

std::string bytes_of(const fs::path& p) {
  std::ifstream is(p, std::ios::binary);
  std::ostringstream os;
  os << is.rdbuf();
  return os.str();
}

std::vector<fs::path> files_under(const fs::path& dir) {
  std::vector<fs::path> out;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_CASE("fuzz crashers: every input that crashed a harness now gives a clean error",
          "[fuzz][bad-input]") {
  const fs::path root = fs::path(PDILC_SOURCE_DIR) / "tests/fuzz/crashers";
  std::size_t replayed = 0;
  for (const auto& h : pdilc::fuzz::harnesses())
    for (const auto& f : files_under(root / h.name)) {
      INFO(h.name << ": " << f.filename().string());
      const std::string b = bytes_of(f);
      CHECK(h.run(reinterpret_cast<const std::uint8_t*>(b.data()), b.size()) == 0);
      ++replayed;
    }
  // The crasher of the TOML readers (toml11 reading past its buffer) is among them.
  CHECK(replayed >= 1);
  CHECK(fs::exists(root / "stage_toml"));
}

TEST_CASE("fuzz seeds: every seed is accepted by its reader", "[fuzz]") {
  const fs::path root = fs::path(PDILC_SOURCE_DIR) / "tests/fuzz/seeds";
  for (const auto& h : pdilc::fuzz::harnesses()) {
    const auto seeds = files_under(root / h.name);
    INFO(h.name);
    CHECK_FALSE(seeds.empty());
    for (const auto& f : seeds) {
      INFO(f.filename().string());
      const std::string b = bytes_of(f);
      // A seed that the reader refuses would only exercise its first check.
      bool accepted = true;
      try {
        const std::string name = f.string();
        if (std::string(h.name) == "trajectory_csv")
          (void)pdilc::parse_trajectory_csv(b, name, 1e-3);
        if (std::string(h.name) == "log_csv") (void)pdilc::ident::read_io_log(name);
        if (std::string(h.name) == "stage_toml") (void)pdilc::parse_stage_toml(b, name);
        if (std::string(h.name) == "tuned_config") (void)pdilc::parse_tuned_config(b, name);
        if (std::string(h.name) == "tune_scenario") {
          pdilc::TuneScenario s;
          pdilc::apply_tune_scenario(b, name, s);
        }
        if (std::string(h.name) == "axis_toml") {
          const pdilc::TomlValue doc = pdilc::parse_toml_text(b, name);
          if (pdilc::TomlTable(doc, "").has("identified"))
            (void)pdilc::ident::load_identified_axis(name);
          else
            (void)pdilc::axis_from_toml(pdilc::TomlTable(doc, ""), 1e-3);
        }
      } catch (const pdilc::Error& e) {
        accepted = false;
        UNSCOPED_INFO(e.what());
      }
      CHECK(accepted);
      CHECK(h.run(reinterpret_cast<const std::uint8_t*>(b.data()), b.size()) == 0);
    }
  }
}
