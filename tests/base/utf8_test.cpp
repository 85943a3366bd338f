// UTF-8 validation against the well-formed byte sequences of RFC 3629 (table 3-7 of the Unicode
// standard), and the one-line rendering of untrusted text in messages.
#include "pdilc/base/utf8.hpp"

#include <catch2/catch.hpp>
#include <cstdint>
#include <string>

using namespace pdilc;

namespace {

// An independent encoder: code point -> UTF-8 (valid for the scalar values only).
std::string encode(std::uint32_t cp) {
  std::string s;
  if (cp < 0x80) {
    s += static_cast<char>(cp);
  } else if (cp < 0x800) {
    s += static_cast<char>(0xC0 | (cp >> 6));
    s += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    s += static_cast<char>(0xE0 | (cp >> 12));
    s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    s += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    s += static_cast<char>(0xF0 | (cp >> 18));
    s += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    s += static_cast<char>(0x80 | (cp & 0x3F));
  }
  return s;
}

}  // namespace

TEST_CASE("UTF-8: every scalar value is accepted, every other sequence refused", "[base][utf8]") {
  // All code points except the surrogates, encoded independently, are well-formed.
  std::string all;
  for (std::uint32_t cp = 1; cp <= 0x10FFFF; ++cp)
    if (cp < 0xD800 || cp > 0xDFFF) all += encode(cp);
  CHECK_FALSE(find_utf8_problem(all).has_value());
  // Every two-byte string is valid exactly when it is ASCII-ASCII or one encoded code point.
  int valid = 0;
  for (int a = 0; a < 256; ++a)
    for (int b = 0; b < 256; ++b) {
      const std::string s{static_cast<char>(a), static_cast<char>(b)};
      const bool expected = (a > 0 && a < 0x80 && b > 0 && b < 0x80) ||
                            (a >= 0xC2 && a <= 0xDF && b >= 0x80 && b <= 0xBF);
      valid += expected;
      if (find_utf8_problem(s).has_value() == expected) FAIL_CHECK("bytes " << a << " " << b);
    }
  CHECK(valid == 127 * 127 + 30 * 64);
  // Overlong forms, surrogates, beyond U+10FFFF, truncation.
  for (const char* bad : {"\xC0\xAF", "\xE0\x80\xAF", "\xF0\x80\x80\xAF", "\xED\xA0\x80",
                          "\xF4\x90\x80\x80", "\xF5\x80\x80\x80", "\xE5", "\xE5\x27"}) {
    INFO(std::string(bad));
    CHECK(find_utf8_problem(bad).has_value());
  }
}

TEST_CASE("UTF-8: the problem's line, byte and description", "[base][utf8]") {
  const auto p = find_utf8_problem("a = 1\nb = 'x\xE5'\n");
  REQUIRE(p);
  CHECK(p->line == 2);
  CHECK(p->column == 7);
  CHECK(p->offset == 12);
  CHECK(p->what == "byte 0xE5 starts a 3-byte sequence but 0x27 follows");
  const std::string nul("ok\n\0", 4);
  const auto q = find_utf8_problem(nul);
  REQUIRE(q);
  CHECK(q->line == 2);
  CHECK(q->what == "NUL byte (0x00)");
  CHECK_FALSE(find_utf8_problem(nul, true).has_value());
  CHECK(find_utf8_problem("\x80")->what == "byte 0x80 is a continuation byte without a lead byte");
  CHECK(find_utf8_problem("µm \xE2\x82")->what ==
        "byte 0xE2 starts a 3-byte sequence but the text ends");
}

TEST_CASE("printable: untrusted text on one line, without escape sequences", "[base][utf8]") {
  CHECK(printable("line one\nline two\r\t\x1b[2J µm") == "line one\\nline two\\r\\t\\x1B[2J µm");
  CHECK(printable("a\xE5z") == "a\\xE5z");
  CHECK(printable(std::string("nul\0!", 5)) == "nul\\x00!");
}

TEST_CASE("quote_cell: one cell for a message, on one line and short", "[base][utf8]") {
  CHECK(quote_cell("1.5") == "\"1.5\"");
  CHECK(quote_cell(std::string("a\0b", 3)) == "\"a\\x00b\"");
  CHECK(quote_cell("a\nb\x1b") == "\"a\\nb\\x1B\"");
  CHECK(quote_cell(std::string(40, '7')) == "\"" + std::string(40, '7') + "\"");
  CHECK(quote_cell(std::string(41, '7')) == "\"" + std::string(40, '7') + "...\" (41 bytes)");
  CHECK(quote_cell("abcdef", 3) == "\"abc...\" (6 bytes)");
  // A cut never splits a UTF-8 sequence: "µ" is 2 bytes, the 3rd and 4th here.
  CHECK(quote_cell("ab\xC2\xB5"
                   "cd",
                   3) == "\"ab...\" (6 bytes)");
  CHECK(quote_cell("ab\xC2\xB5"
                   "cd",
                   4) == "\"ab\xC2\xB5...\" (6 bytes)");
}
