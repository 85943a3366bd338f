#pragma once
// Nothing is half-written: every output file is written to a temporary file beside it and then
// renamed over the target, so a reader sees the old file or the whole new one.
#include <cstddef>
#include <string>

#include "pdilc/base/size_limits.hpp"

namespace pdilc {

void write_file_atomic(const std::string& path, const std::string& content);
// Creates a directory (and its parents); throws naming the path on failure.
void make_directories(const std::string& path);
// Reads a whole file ("-": standard input); throws naming the path if it is missing, a
// directory, a FIFO, a device or a socket (a FIFO without a writer would block forever),
// unreadable or larger than `max_bytes`.
std::string read_file(const std::string& path, std::size_t max_bytes = kMaxInputFileBytes);

}  // namespace pdilc
