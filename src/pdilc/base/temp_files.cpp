#include "pdilc/base/temp_files.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <random>
#include <set>

#include "pdilc/base/error.hpp"

namespace fs = std::filesystem;

namespace pdilc {
namespace {

constexpr const char* kMarker = ".pdilc-tmp-";

// A random token per process: a later process with the same pid (common in containers, where
// pids start small) recognises the leftovers of the earlier one as not its own.
std::string make_token() {
  std::random_device rd;
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(rd()));
  return buf;
}

class Registry {
 public:
  // Normal exit: whatever is still registered goes (unless a signal path holds the lock, in
  // which case it has removed everything already).
  ~Registry() {
    if (!m_.try_lock()) return;
    remove_locked();
    m_.unlock();
  }

  std::string add(const fs::path& dir, const std::string& name) {
    std::lock_guard<std::mutex> lock(m_);
    const std::string path =
        (dir / (prefix_locked() + std::to_string(counter_++) + "-" + name)).string();
    paths_.insert(path);
    return path;
  }

  void forget(const std::string& path) {
    std::lock_guard<std::mutex> lock(m_);
    paths_.erase(path);
  }

  bool first_scan(const std::string& dir) {
    std::lock_guard<std::mutex> lock(m_);
    return scanned_.insert(dir).second;
  }

  std::string token() {
    std::lock_guard<std::mutex> lock(m_);
    prefix_locked();
    return token_;
  }

  // The signal path: the lock is never released, so that no thread registers (and creates)
  // anything new before the process ends.
  void close_for_exit() {
    m_.lock();
    remove_locked();
  }

 private:
  std::string prefix_locked() {
    if (token_.empty()) token_ = make_token();
    return std::string(kMarker) + std::to_string(::getpid()) + "-" + token_ + "-";
  }

  void remove_locked() {
    for (const auto& p : paths_) {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
    paths_.clear();
  }

  std::mutex m_;
  std::set<std::string> paths_, scanned_;
  std::string token_;
  unsigned long counter_ = 0;
};

Registry& registry() {
  static Registry r;
  return r;
}

// The pid and token of a temporary's name, or false if the name is not one.
bool parse_name(const std::string& name, long& pid, std::string& token) {
  const std::string marker = kMarker;
  if (name.compare(0, marker.size(), marker) != 0) return false;
  std::size_t i = marker.size(), j = i;
  while (j < name.size() && name[j] >= '0' && name[j] <= '9') ++j;
  if (j == i || j - i > 9 || j >= name.size() || name[j] != '-') return false;
  pid = std::stol(name.substr(i, j - i));
  const std::size_t k = name.find('-', j + 1);
  if (k == std::string::npos) return false;
  token = name.substr(j + 1, k - j - 1);
  return true;
}

bool process_runs(long pid) {
  // EPERM: the process exists (another user's).
  return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

}  // namespace

const char* temporary_marker() { return kMarker; }

bool is_temporary_name(const std::string& file_name) {
  long pid = 0;
  std::string token;
  return parse_name(file_name, pid, token);
}

std::string make_temporary_path(const std::string& target) {
  const fs::path t(target);
  const fs::path dir = t.has_parent_path() ? t.parent_path() : fs::path(".");
  remove_stale_temporaries(dir.string());
  return registry().add(t.has_parent_path() ? t.parent_path() : fs::path(), t.filename().string());
}

std::string make_temporary_directory(const std::string& purpose) {
  const fs::path base = fs::temp_directory_path();
  remove_stale_temporaries(base.string());
  const std::string path = registry().add(base, purpose);
  std::error_code ec;
  require(fs::create_directory(path, ec), path, ": cannot create a temporary directory",
          ec ? ": " + ec.message() : std::string(": it exists"));
  return path;
}

void forget_temporary(const std::string& path) { registry().forget(path); }

void remove_temporary(const std::string& path) {
  std::error_code ec;
  fs::remove_all(path, ec);
  registry().forget(path);
}

void remove_all_temporaries() { registry().close_for_exit(); }

int remove_stale_temporaries(const std::string& dir) {
  std::error_code ec;
  const fs::path where = fs::absolute(dir, ec);
  if (!registry().first_scan((ec ? fs::path(dir) : where).lexically_normal().string())) return 0;
  fs::directory_iterator it(dir, ec), end;
  if (ec) return 0;  // a directory that does not exist yet holds nothing stale
  const long self = ::getpid();
  const std::string mine = registry().token();
  int removed = 0;
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    long pid = 0;
    std::string token;
    if (!parse_name(it->path().filename().string(), pid, token)) continue;
    const bool stale = pid == self ? token != mine : !process_runs(pid);
    if (!stale) continue;
    std::error_code rm;
    fs::remove_all(it->path(), rm);
    removed += rm ? 0 : 1;
  }
  return removed;
}

}  // namespace pdilc
