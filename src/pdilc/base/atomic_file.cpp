#include "pdilc/base/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "pdilc/base/error.hpp"
#include "pdilc/base/temp_files.hpp"

namespace pdilc {

void make_directories(const std::string& path) {
  if (path.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  require(!ec, path, ": cannot create directory: ", ec.message());
}

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::filesystem::path target(path);
  if (target.has_parent_path()) make_directories(target.parent_path().string());
  std::error_code ec;
  require(!std::filesystem::is_directory(target, ec), path,
          ": is a directory: expected a file name");
  const std::string tmp = make_temporary_path(path);
  {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os) {
      const std::string why = std::strerror(errno);
      remove_temporary(tmp);
      fail(path, ": cannot write file: ", why);
    }
    os << content;
    os.flush();
    if (!os) {
      const std::string why = std::strerror(errno);
      os.close();
      remove_temporary(tmp);
      fail(path, ": write failed: ", why);
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    remove_temporary(tmp);
    fail(path, ": cannot rename the temporary file into place: ", why);
  }
  forget_temporary(tmp);
}

namespace {

const char* file_kind(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// Reads fd to its end in blocks, so that standard input cannot exceed the limit either.
std::string read_all(int fd, const std::string& path, std::size_t max_bytes) {
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const ssize_t got = ::read(fd, buf, sizeof buf);
    if (got < 0 && errno == EINTR) continue;
    require(got >= 0, path, ": read error: ", std::strerror(errno));
    if (got == 0) return text;
    text.append(buf, static_cast<std::size_t>(got));
    require(text.size() <= max_bytes, path, ": more than the ",
            memory_text(static_cast<double>(max_bytes)), " this kind of input file may have");
  }
}

}  // namespace

std::string read_file(const std::string& path, std::size_t max_bytes) {
  if (path == "-") return read_all(STDIN_FILENO, path, max_bytes);
  // Opened without blocking and checked on the descriptor itself: a FIFO without a writer
  // would block open() (and read()) forever, and a check on the name before opening could be
  // overtaken by a rename.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int why = errno;
    std::error_code ec;
    require(std::filesystem::exists(path, ec), path, ": cannot open file (does it exist?)");
    fail(path, ": cannot open file: ", std::strerror(why));
  }
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  require(::fstat(fd, &st) == 0, path, ": cannot open file: ", std::strerror(errno));
  // An ifstream opens a directory and reads nothing: say what it is rather than "empty file".
  require(!S_ISDIR(st.st_mode), path, ": is a directory: expected a file");
  require(S_ISREG(st.st_mode), path, ": is ", file_kind(st.st_mode),
          ": expected a regular file (or - for standard input)");
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  require(size <= max_bytes, path, ": ", memory_text(static_cast<double>(size)),
          ": larger than the ", memory_text(static_cast<double>(max_bytes)),
          " this kind of input file may have");
  return read_all(fd, path, max_bytes);
}

}  // namespace pdilc
