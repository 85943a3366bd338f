// The strict TOML reader: what toml11 must never see (text that is not UTF-8, NUL bytes, lines
// and documents too long), and the one range-checked reader of integer fields.
#include "pdilc/io/toml_fields.hpp"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "pdilc/base/error.hpp"
#include "pdilc/base/size_limits.hpp"

using namespace pdilc;
using Catch::Contains;
using Catch::StartsWith;

TEST_CASE("TOML text that is not UTF-8 is refused before parsing, naming line and byte",
          "[io][toml][bad-input]") {
  // The three bytes that made toml11 3.7.1 read past its buffer.
  REQUIRE_THROWS_WITH(parse_toml_text("'\xE5'", "r.toml"),
                      "r.toml:1: byte 2 of the line (offset 1): not UTF-8: byte 0xE5 starts a "
                      "3-byte sequence but 0x27 follows; a TOML document must be UTF-8 text");
  REQUIRE_THROWS_WITH(parse_toml_text("a = 1\nb = \"\xC0\xAF\"\n", "s.toml"),
                      Contains("s.toml:2: byte 6 of the line") && Contains("not UTF-8"));
  REQUIRE_THROWS_WITH(parse_toml_text(std::string("a = 1\n# \0\n", 10), "n.toml"),
                      Contains("n.toml:2: byte 3 of the line") && Contains("NUL byte (0x00)"));
  // Valid UTF-8 is parsed as before.
  const TomlValue doc = parse_toml_text("unit = \"µm\"\n", "u.toml");
  CHECK(TomlTable(doc, "").string_or("unit", "") == "µm");
}

TEST_CASE("TOML documents and lines over the limits are refused", "[io][toml][bad-input]") {
  std::string line = "a = [" + std::string(kMaxTomlLineBytes, ' ') + "1]\n";
  REQUIRE_THROWS_WITH(parse_toml_text("x = 1\n" + line, "long.toml"),
                      Contains("long.toml:2: a line of 4103 bytes: longer than the 4096 bytes"));
  // The same values over several lines are fine.
  std::string split = "a = [\n";
  for (int i = 0; i < 2000; ++i) split += "  1.5,\n";
  CHECK(TomlTable(parse_toml_text(split + "]\n", "split.toml"), "").numbers("a").size() == 2000);
  const std::string big(kMaxTomlBytes + 1, '\n');
  REQUIRE_THROWS_WITH(parse_toml_text(big, "big.toml"),
                      Contains("big.toml: 16.8 MB of TOML: larger than the 16.8 MB"));
}

TEST_CASE("TOML files: a directory, a missing file", "[io][toml][bad-input]") {
  const std::string dir = std::filesystem::temp_directory_path().string();
  REQUIRE_THROWS_WITH(parse_toml_file(dir), dir + ": is a directory: expected a file");
  REQUIRE_THROWS_WITH(parse_toml_file("/nonexistent/x.toml"),
                      "/nonexistent/x.toml: cannot open file (does it exist?)");
}

TEST_CASE("integer fields: range-checked, never narrowed", "[io][toml][bad-input]") {
  const TomlValue doc = parse_toml_text(
      "small = 3\nbig = 4294967298\nneg = -1\nfloat = 2.0\nlist = [1, 2, 4294967297]\n", "i.toml");
  const TomlTable t(doc, "sec");
  CHECK(t.integer<int>("small", 0, 10) == 3);
  CHECK(t.integer_or<int>("absent", 0, 10, 7) == 7);
  // 4294967298 as an int would be 2.
  REQUIRE_THROWS_WITH(t.integer<int>("big", 0, 1000000),
                      "i.toml:2: sec.big: expected an integer in [0, 1000000], got 4294967298");
  // The type's own range clamps the bounds.
  REQUIRE_THROWS_WITH(t.integer<int>("big", 0, 1LL << 40),
                      "i.toml:2: sec.big: expected an integer in [0, 2147483647], got 4294967298");
  CHECK(t.integer<long long>("big", 0, 1LL << 40) == 4294967298LL);
  REQUIRE_THROWS_WITH(t.integer<unsigned>("neg", 0, 10),
                      "i.toml:3: sec.neg: expected an integer in [0, 10], got -1");
  REQUIRE_THROWS_WITH(t.integer<int>("float", 0, 10),
                      "i.toml:4: sec.float: expected an integer in [0, 10], got floating");
  REQUIRE_THROWS_WITH(t.integer<int>("absent", 0, 10),
                      Contains("sec.absent: missing (expected an integer in [0, 10])"));
  REQUIRE_THROWS_WITH(t.integers("list", 1, 100),
                      "i.toml:5: sec.list[2]: expected an integer in [1, 100], got 4294967297");
}

namespace {
std::string nested(const std::string& open, const std::string& close, int n,
                   const std::string& sep) {
  std::string s;
  for (int i = 0; i < n; ++i) s += open + sep;
  for (int i = 0; i < n; ++i) s += close + sep;
  return s;
}
}  // namespace

TEST_CASE("F1: arrays and inline tables nested too deep are refused before toml11 recurses",
          "[io][toml][bad-input]") {
  // 10 000 levels, one bracket a line (40 kB, under every other limit): toml11 overflowed the
  // stack (SIGSEGV).
  const std::string deep = "a = 1\nextra = " + nested("[", "]", 10000, "\n");
  REQUIRE(deep.size() < kMaxTomlBytes);
  REQUIRE_THROWS_WITH(parse_toml_text(deep, "d.toml"),
                      "d.toml:34: column 1: arrays and inline tables nested 33 deep: deeper than "
                      "the 32 levels a TOML document may have");
  REQUIRE_THROWS_WITH(parse_toml_text("x = " + nested("[", "]", 1900, ""), "w.toml"),
                      Contains("w.toml:1: column 37: arrays and inline tables nested 33 deep"));
  std::string tables = "t = ";
  for (int i = 0; i < 40; ++i) tables += "{a = ";
  tables += "1" + std::string(40, '}') + "\n";
  REQUIRE_THROWS_WITH(parse_toml_text(tables, "t.toml"),
                      Contains("t.toml:1: column ") && Contains("nested 33 deep"));
  // At the limit the document is read; brackets in strings, comments and table headers do not
  // count.
  const TomlValue ok = parse_toml_text("x = " + nested("[", "]", 32, "") + "\n", "ok.toml");
  CHECK(TomlTable(ok, "").has("x"));
  const std::string brackets(100, '[');
  std::string quoted_text = "s = \"" + brackets + "\\\"" + brackets + "\"\nl = '" + brackets +
                            "'\n# " + brackets + "\nm = \"\"\"\n" + brackets + "\n\"\"\"\nn = '''" +
                            brackets + "'''\n";
  for (int i = 0; i < 100; ++i) quoted_text += "[[p]]\nv = [[1], [2]]\n";
  const TomlValue q = parse_toml_text(quoted_text, "q.toml");
  CHECK(TomlTable(q, "").string_or("s", "") == brackets + "\"" + brackets);
  CHECK(q.at("p").as_array().size() == 100);
}

TEST_CASE("F5: duplicate keys and unclosed arrays, in a user's words", "[io][toml][bad-input]") {
  // Used to read "toml::insert_value: value ("kp") already exists."
  const auto error = [](const std::string& text) {
    try {
      parse_toml_text(text, "s.toml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  const std::string dup = error("[x.feedback]\nkp = 3.0\nki = 1.0\nkp = 1.0\n");
  CHECK_THAT(dup, StartsWith("s.toml:") && Contains(": column ") &&
                      Contains(": TOML syntax error: key \"kp\" defined twice (a key may appear "
                               "once in a table)"));
  CHECK_THAT(error("[x]\na = 1\n[x]\n"),
             Contains("table [x] defined twice (a table may appear once in a document)"));
  for (const std::string& text :
       {std::string("a = [1, 2,\n"), std::string("a = [1, 2\nb = 3\n"), std::string("a = [\n"),
        std::string("[x]\n[x]\n"), std::string("a = {b = 1\n"), std::string("a = 1\na = 2\n")}) {
    const std::string msg = error(text);
    INFO(text << " -> " << msg);
    CHECK_THAT(msg, StartsWith("s.toml:") && Contains(": TOML syntax error: "));
    CHECK(msg.find("toml::") == std::string::npos);
    CHECK(msg.find('\n') == std::string::npos);
  }
}
