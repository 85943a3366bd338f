#include "pdilc/base/size_limits.hpp"

#include <cmath>
#include <cstdio>

#include "pdilc/base/error.hpp"

namespace pdilc {

std::string memory_text(double bytes) {
  static const char* units[] = {"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (bytes >= 1000.0 && u < 6) bytes /= 1000.0, ++u;
  char buf[64];
  std::snprintf(buf, sizeof buf, u == 0 || bytes >= 1000.0 ? "%.0f %s" : "%.3g %s", bytes,
                units[u]);
  return buf;
}

std::string size_message(double count, std::size_t limit, double count_bytes, double limit_bytes,
                         const std::string& unit) {
  char n[64];
  std::snprintf(n, sizeof n, std::isfinite(count) && std::abs(count) < 1e15 ? "%.0f" : "%.3g",
                count);
  if (!std::isfinite(count) || count < 0.0)
    return std::string(n) + " " + unit + ": expected between 0 and " + std::to_string(limit) + " " +
           unit;
  return std::string(n) + " " + unit + " would need " + memory_text(count_bytes) +
         " of memory; the limit is " + std::to_string(limit) + " " + unit + " (" +
         memory_text(limit_bytes) + ")";
}

std::size_t require_size(double count, std::size_t limit, double bytes_each,
                         const std::string& what, const std::string& unit) {
  if (std::isfinite(count) && count >= 0.0 && count <= static_cast<double>(limit))
    return static_cast<std::size_t>(count);
  fail(what, ": ",
       size_message(count, limit, count * bytes_each, static_cast<double>(limit) * bytes_each,
                    unit));
}

void require_thread_count(long long threads, const std::string& option) {
  require(threads >= 1 && threads <= kMaxThreads, option, " ", threads, ": expected 1..",
          kMaxThreads);
}

}  // namespace pdilc
