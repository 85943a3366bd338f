#include "pdilc/io/toml_fields.hpp"

#include <cctype>
#include <cmath>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/integer_text.hpp"
#include "pdilc/base/size_limits.hpp"
#include "pdilc/base/utf8.hpp"

namespace pdilc {
namespace {

std::string type_name(const TomlValue& v) {
  std::ostringstream os;
  os << v.type();
  return os.str();
}

// toml11's wording of the two mistakes hand-edited files make most, in the words of a user:
// `value ("kp") already exists.` and `array did not closed by ']'`.
std::string plain_words(std::string line) {
  for (const char* what : {"value", "table"}) {
    const std::string head = std::string(what) + " (\"";
    const auto end = line.find("\") already exists");
    if (line.compare(0, head.size(), head) == 0 && end != std::string::npos)
      return (what[0] == 'v' ? "key \"" : "table [") + line.substr(head.size(), end - head.size()) +
             (what[0] == 'v' ? "\" defined twice (a key may appear once in a table)"
                             : "] defined twice (a table may appear once in a document)");
  }
  const auto p = line.find("did not closed");
  if (p != std::string::npos) line.replace(p, 14, "is not closed");
  return line;
}

// toml11's messages span several lines and start with the name of its parsing function
// ("toml::parse_array: ", "toml::insert_value: "), which tells a user nothing: keep the first
// meaningful line without it.
std::string first_line(const std::string& what) {
  std::istringstream is(what);
  std::string line;
  while (std::getline(is, line)) {
    const auto pos = line.find("[error]");
    if (pos != std::string::npos) line = line.substr(pos + 7);
    while (!line.empty() && line.front() == ' ') line.erase(line.begin());
    if (line.empty()) continue;
    // "toml::detail::parse_key: ", "toml::parse_array:" and the like.
    while (line.compare(0, 6, "toml::") == 0) {
      std::size_t end = 6;
      while (end < line.size() && (std::isalnum(static_cast<unsigned char>(line[end])) ||
                                   line[end] == '_' || line[end] == ':'))
        ++end;
      if (end < 2 || line.compare(end - 1, 1, ":") != 0) break;
      line.erase(0, end);
      while (!line.empty() && line.front() == ' ') line.erase(line.begin());
    }
    if (!line.empty()) return plain_words(line);
  }
  return what;
}

TomlValue parse_stream(std::istream& is, const std::string& name) {
  try {
    return toml::parse<toml::discard_comments>(is, name);
  } catch (const toml::exception& e) {
    fail(name, ":", e.location().line(), ": column ", e.location().column(),
         ": TOML syntax error: ", printable(first_line(e.what())));
  } catch (const std::exception& e) {
    fail(name, ": cannot parse TOML: ", printable(first_line(e.what())));
  }
}

// What toml11 must never see: text that is not UTF-8 or holds a NUL byte (toml11 3.7 reads
// past the end of its buffer on some invalid sequences), more than kMaxTomlBytes, or a line
// longer than kMaxTomlLineBytes (toml11's time grows with the square of a line's length).
void require_toml_text(const std::string& text, const std::string& name) {
  require(text.size() <= kMaxTomlBytes, name, ": ", memory_text(static_cast<double>(text.size())),
          " of TOML: larger than the ", memory_text(static_cast<double>(kMaxTomlBytes)),
          " a TOML document may have");
  if (const auto p = find_utf8_problem(text))
    fail(name, ":", p->line, ": byte ", p->column, " of the line (offset ", p->offset,
         "): not UTF-8: ", p->what, "; a TOML document must be UTF-8 text");
  std::size_t line = 1, start = 0;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i < text.size() && text[i] != '\n') continue;
    if (i - start > kMaxTomlLineBytes)
      fail(name, ":", line, ": a line of ", i - start, " bytes: longer than the ",
           kMaxTomlLineBytes, " bytes a TOML line may have (break long arrays over several lines)");
    ++line, start = i + 1;
  }
}

// Arrays and inline tables nested deeper than kMaxTomlNesting: toml11 would recurse once a level
// and overflow the stack. Brackets inside strings and comments do not count; the text is UTF-8
// and its lines short (checked first), and a string left open ends at its line, as toml11 reads it.
void require_toml_nesting(const std::string& text, const std::string& name) {
  std::size_t depth = 0, line = 1, line_start = 0;
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n; ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line, line_start = i + 1;
    } else if (c == '#') {
      while (i + 1 < n && text[i + 1] != '\n') ++i;
    } else if (c == '"' || c == '\'') {
      const bool basic = c == '"';
      if (text.compare(i, 3, std::string(3, c)) == 0) {  // multi-line string: may span lines
        for (i += 3; i < n && text.compare(i, 3, std::string(3, c)) != 0; ++i) {
          if (basic && text[i] == '\\') ++i;
          if (i < n && text[i] == '\n') ++line, line_start = i + 1;
        }
        i += 2;
        while (i + 1 < n && text[i + 1] == c) ++i;  // up to two quotes belong to the string
      } else {
        for (++i; i < n && text[i] != c && text[i] != '\n'; ++i)
          if (basic && text[i] == '\\' && i + 1 < n && text[i + 1] != '\n') ++i;
        if (i < n && text[i] == '\n') --i;  // counted by the loop
      }
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxTomlNesting)
        fail(name, ":", line, ": column ", i - line_start + 1, ": arrays and inline tables nested ",
             depth, " deep: deeper than the ", kMaxTomlNesting, " levels a TOML document may have");
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

}  // namespace

TomlValue parse_toml_file(const std::string& path) {
  return parse_toml_text(read_file(path, kMaxTomlBytes), path);
}

TomlValue parse_toml_text(const std::string& text, const std::string& name) {
  require_toml_text(text, name);
  require_toml_nesting(text, name);
  std::istringstream is(text);
  return parse_stream(is, name);
}

std::string toml_where(const TomlValue& v) {
  const auto loc = v.location();
  return loc.file_name() + ":" + std::to_string(loc.line());
}

TomlTable::TomlTable(const TomlValue& table, std::string path)
    : table_(&table), path_(std::move(path)) {
  if (!table.is_table())
    fail(toml_where(table), ": ", path_.empty() ? "document" : path_, ": expected a table, got ",
         type_name(table));
}

void TomlTable::fail_at(const std::string& key, const std::string& what) const {
  const std::string where = has(key) ? toml_where(table_->at(key)) : toml_where(*table_);
  fail(where, ": ", field(key), ": ", what);
}

void TomlTable::allow_only(std::initializer_list<const char*> allowed) const {
  for (const auto& [key, v] : table_->as_table()) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(toml_where(v), ": ", field(key), ": unknown key (expected one of: ", list, ")");
    }
  }
}

bool TomlTable::has(const std::string& key) const { return table_->as_table().count(key) > 0; }

double TomlTable::number(const std::string& key) const {
  if (!has(key)) fail_at(key, "missing (expected a number)");
  const auto& v = table_->at(key);
  double x = 0.0;
  if (v.is_integer())
    x = static_cast<double>(v.as_integer());
  else if (v.is_floating())
    x = v.as_floating();
  else
    fail_at(key, "expected a number, got " + type_name(v));
  if (!std::isfinite(x)) fail_at(key, "expected a finite number, got " + std::to_string(x));
  return x;
}

double TomlTable::number_or(const std::string& key, double fallback) const {
  return has(key) ? number(key) : fallback;
}

std::optional<double> TomlTable::optional_number(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return number(key);
}

long long TomlTable::checked_element(const TomlValue& v, const std::string& field, long long lo,
                                     long long hi) const {
  // toml11 saturates a literal beyond 64 bits to the extreme values: they are never in range.
  constexpr long long kTop = std::numeric_limits<long long>::max();
  constexpr long long kBottom = std::numeric_limits<long long>::min();
  lo = std::max(lo, kBottom + 1);
  hi = std::min(hi, kTop - 1);
  const std::string range = integer_range_text(lo, hi);
  if (!v.is_integer()) fail(toml_where(v), ": ", field, ": ", range, ", got ", type_name(v));
  const long long x = v.as_integer();
  if (x < lo || x > hi)
    fail(toml_where(v), ": ", field, ": ", range, ", got ", x,
         x == kTop || x == kBottom ? " (or a number beyond 64 bits)" : "");
  return x;
}

long long TomlTable::checked_integer(const std::string& key, long long lo, long long hi) const {
  if (!has(key)) fail_at(key, "missing (" + integer_range_text(lo, hi) + ")");
  return checked_element(table_->at(key), field(key), lo, hi);
}

std::vector<long long> TomlTable::integers(const std::string& key, long long lo,
                                           long long hi) const {
  if (!has(key)) fail_at(key, "missing (expected an array of integers)");
  const auto& v = table_->at(key);
  if (!v.is_array()) fail_at(key, "expected an array of integers, got " + type_name(v));
  std::vector<long long> out;
  const auto& arr = v.as_array();
  for (std::size_t i = 0; i < arr.size(); ++i)
    out.push_back(checked_element(arr[i], field(key) + "[" + std::to_string(i) + "]", lo, hi));
  return out;
}

std::string TomlTable::string_or(const std::string& key, const std::string& fallback) const {
  if (!has(key)) return fallback;
  const auto& v = table_->at(key);
  if (!v.is_string()) fail_at(key, "expected a string, got " + type_name(v));
  return v.as_string().str;
}

bool TomlTable::boolean_or(const std::string& key, bool fallback) const {
  if (!has(key)) return fallback;
  const auto& v = table_->at(key);
  if (!v.is_boolean()) fail_at(key, "expected true or false, got " + type_name(v));
  return v.as_boolean();
}

std::vector<double> TomlTable::numbers(const std::string& key) const {
  if (!has(key)) fail_at(key, "missing (expected an array of numbers)");
  const auto& v = table_->at(key);
  if (!v.is_array()) fail_at(key, "expected an array of numbers, got " + type_name(v));
  std::vector<double> out;
  const auto& arr = v.as_array();
  for (size_t i = 0; i < arr.size(); ++i) {
    const auto& e = arr[i];
    double x = 0.0;
    if (e.is_integer())
      x = static_cast<double>(e.as_integer());
    else if (e.is_floating())
      x = e.as_floating();
    else
      fail(toml_where(e), ": ", field(key), "[", i, "]: expected a number, got ", type_name(e));
    if (!std::isfinite(x))
      fail(toml_where(e), ": ", field(key), "[", i, "]: expected a finite number");
    out.push_back(x);
  }
  return out;
}

std::vector<std::string> TomlTable::strings(const std::string& key) const {
  if (!has(key)) fail_at(key, "missing (expected an array of strings)");
  const auto& v = table_->at(key);
  if (!v.is_array()) fail_at(key, "expected an array of strings, got " + type_name(v));
  std::vector<std::string> out;
  const auto& arr = v.as_array();
  for (std::size_t i = 0; i < arr.size(); ++i) {
    if (!arr[i].is_string())
      fail(toml_where(arr[i]), ": ", field(key), "[", i, "]: expected a string, got ",
           type_name(arr[i]));
    out.push_back(arr[i].as_string().str);
  }
  return out;
}

std::optional<TomlTable> TomlTable::optional_table(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  const auto& v = table_->at(key);
  if (!v.is_table()) fail_at(key, "expected a table, got " + type_name(v));
  return TomlTable(v, field(key));
}

TomlTable TomlTable::table(const std::string& key) const {
  auto t = optional_table(key);
  if (!t) fail_at(key, "missing table [" + field(key) + "]");
  return *t;
}

}  // namespace pdilc
