#include "pdilc/base/utf8.hpp"

#include <cstdio>

namespace pdilc {
namespace {

std::string hex(unsigned char c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", c);
  return buf;
}

// Length of the well-formed sequence starting at text[i] (1..4), or 0 with `why` set.
std::size_t sequence_length(std::string_view text, std::size_t i, std::string& why) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = b(i);
  if (c == 0x00) {
    why = "NUL byte (0x00)";
    return 0;
  }
  if (c < 0x80) return 1;
  std::size_t len = 0;
  // The allowed range of the second byte (RFC 3629, section 4) excludes overlong forms,
  // surrogates and code points above U+10FFFF.
  unsigned char lo = 0x80, hi = 0xBF;
  if (c >= 0xC2 && c <= 0xDF) {
    len = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    len = 3;
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    len = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
  } else {
    why = c <= 0xBF ? "byte " + hex(c) + " is a continuation byte without a lead byte"
                    : "byte " + hex(c) + " never occurs in UTF-8";
    return 0;
  }
  for (std::size_t k = 1; k < len; ++k) {
    if (i + k >= text.size()) {
      why = "byte " + hex(c) + " starts a " + std::to_string(len) +
            "-byte sequence but the text ends";
      return 0;
    }
    const unsigned char n = b(i + k);
    const unsigned char l = k == 1 ? lo : 0x80, h = k == 1 ? hi : 0xBF;
    if (n < l || n > h) {
      why = "byte " + hex(c) + " starts a " + std::to_string(len) + "-byte sequence but " + hex(n) +
            " follows";
      if (k == 1 && n >= 0x80 && n <= 0xBF) why += " (an overlong form, a surrogate or > U+10FFFF)";
      return 0;
    }
  }
  return len;
}

}  // namespace

std::optional<Utf8Problem> find_utf8_problem(std::string_view text, bool allow_nul) {
  std::size_t line = 1, line_start = 0;
  for (std::size_t i = 0; i < text.size();) {
    std::string why;
    const std::size_t len = allow_nul && text[i] == '\0' ? 1 : sequence_length(text, i, why);
    if (len == 0) return Utf8Problem{i, line, i - line_start + 1, why};
    if (text[i] == '\n') ++line, line_start = i + 1;
    i += len;
  }
  return std::nullopt;
}

std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    std::string why;
    const std::size_t len = sequence_length(text, i, why);
    if (len > 1) {
      out.append(text.substr(i, len));
      i += len;
      continue;
    }
    if (c == '\n')
      out += "\\n";
    else if (c == '\r')
      out += "\\r";
    else if (c == '\t')
      out += "\\t";
    else if (c < 0x20 || c == 0x7F || len == 0) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
    ++i;
  }
  return out;
}

std::string quote_cell(std::string_view text, std::size_t max_bytes) {
  if (text.size() <= max_bytes) return "\"" + printable(text) + "\"";
  std::size_t cut = max_bytes;
  // Never split a UTF-8 sequence: back off over continuation bytes (at most 3).
  for (int k = 0; k < 3 && cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80; ++k)
    --cut;
  return "\"" + printable(text.substr(0, cut)) + "...\" (" + std::to_string(text.size()) +
         " bytes)";
}

}  // namespace pdilc
