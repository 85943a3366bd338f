#pragma once
// Command-line errors caught by CLI11 (a value that is not a number or does not fit its type, a
// negative value for an unsigned option, an unknown subcommand or option, a missing argument),
// reported as pdilc reports any bad input: one line "pdilc: ..." naming the option and what was
// expected, for exit status 1. CLI11's own report is two lines without the prefix, and its exit
// codes (104, 106, 109, ...) mean nothing to a script.
#include <CLI/CLI.hpp>
#include <string>

namespace pdilc::cli {

// The one-line message (without "pdilc: " and the newline) for `e`, thrown while parsing
// argv[1..argc-1] into `app`.
std::string parse_error_message(const CLI::App& app, const CLI::ParseError& e, int argc,
                                const char* const* argv);

}  // namespace pdilc::cli
