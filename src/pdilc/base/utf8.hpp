#pragma once
// UTF-8 checks for text pdilc reads (TOML documents must be UTF-8, RFC 3629 and TOML 1.0) and
// the one-line rendering of untrusted text inside an error message.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace pdilc {

struct Utf8Problem {
  std::size_t offset = 0;  // byte offset of the first bad byte (0-based)
  std::size_t line = 1;    // its line (1-based)
  std::size_t column = 1;  // its byte within that line (1-based)
  std::string what;        // e.g. "byte 0xE5 starts a 3-byte sequence but 0x27 follows"
};

// The first byte sequence that is not well-formed UTF-8 (overlong forms, surrogates, code
// points above U+10FFFF, truncated or stray continuation bytes), or a NUL byte unless
// `allow_nul`; none if clean.
std::optional<Utf8Problem> find_utf8_problem(std::string_view text, bool allow_nul = false);

// `text` on one line for a message: control characters and bytes that are not UTF-8 become
// escapes (\n, \t, \x1B, ...), so that a file's content quoted in an error can
// neither break the line nor send terminal escape sequences.
std::string printable(std::string_view text);

// How a message quotes one cell, value or argument taken from input: `printable(text)` in double
// quotes, cut after the first `max_bytes` bytes (at a character boundary) with "..." and the
// whole length, so that a 100 000-digit number does not become a 100 kB line:
// "0.0\x0003", "99999999...99999999..." (100000 bytes).
std::string quote_cell(std::string_view text, std::size_t max_bytes = 40);

}  // namespace pdilc
