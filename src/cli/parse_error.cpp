#include "parse_error.hpp"

#include "pdilc/base/utf8.hpp"

namespace pdilc::cli {
namespace {

// The subcommand being parsed when the error came (none: the program itself).
const CLI::App* parsed_subcommand(const CLI::App& app) {
  const auto subs = app.get_subcommands();
  return subs.empty() ? nullptr : subs.back();
}

// What a value of CLI11's type name must look like.
std::string expected_of(const std::string& type) {
  if (type == "INT") return "an integer";
  if (type == "UINT") return "a non-negative integer";
  if (type == "FLOAT") return "a number";
  return "a value of type " + type;
}

// "Could not convert: --iterations = abc" -> `--iterations "abc": expected an integer`.
std::string conversion_message(const CLI::App& app, const CLI::App* sub, const std::string& what) {
  const std::string head = "Could not convert: ";
  const auto eq = what.find(" = ");
  if (what.compare(0, head.size(), head) != 0 || eq == std::string::npos) return printable(what);
  const std::string name = what.substr(head.size(), eq - head.size());
  const std::string value = what.substr(eq + 3);
  const CLI::Option* opt = sub ? sub->get_option_no_throw(name) : nullptr;
  if (!opt) opt = app.get_option_no_throw(name);
  std::string expected = "expected a value its option accepts";
  if (opt) {
    std::string type = opt->get_type_name();
    expected = "expected " + expected_of(type) + " (" + type + ")";
  }
  return printable(name) + " " + quote_cell(value) + ": " + expected;
}

std::string subcommand_names(const CLI::App& app) {
  std::string names;
  for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; }))
    names += (names.empty() ? "" : ", ") + s->get_name();
  return names;
}

}  // namespace

std::string parse_error_message(const CLI::App& app, const CLI::ParseError& e, int argc,
                                const char* const* argv) {
  const CLI::App* sub = parsed_subcommand(app);
  const std::string help =
      " (see pdilc" + (sub ? " " + sub->get_name() : std::string()) + " --help)";
  std::string what = e.what();
  // A first word that names no subcommand: CLI11 says only "A subcommand is required".
  const std::string first = argc > 1 ? argv[1] : "";
  const bool known =
      !app.get_subcommands([&](const CLI::App* s) { return s->check_name(first); }).empty();
  if (!sub && !first.empty() && first[0] != '-' && !known)
    return quote_cell(first) + ": unknown subcommand (expected one of: " + subcommand_names(app) +
           ")";
  if (!sub && dynamic_cast<const CLI::RequiredError*>(&e))
    return "expected a subcommand (one of: " + subcommand_names(app) + ")" + help;
  if (dynamic_cast<const CLI::ConversionError*>(&e))
    return conversion_message(app, sub, what) + help;
  if (what.size() > 300) {
    std::size_t cut = 300;  // never inside a UTF-8 sequence
    while (cut > 0 && (static_cast<unsigned char>(what[cut]) & 0xC0) == 0x80) --cut;
    what = what.substr(0, cut) + "...";
  }
  return printable(what) + help;
}

}  // namespace pdilc::cli
