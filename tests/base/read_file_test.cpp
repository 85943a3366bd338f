// read_file, the one reader of input files: what is not a regular file is refused at once (F9:
// a FIFO without a writer used to block forever), naming the path and what it is.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/error.hpp"

using namespace pdilc;

TEST_CASE("F9: a FIFO, a device: refused without blocking, naming what they are",
          "[base][bad-input]") {
  const std::string fifo = (std::filesystem::temp_directory_path() /
                            ("pdilc_fifo_" + std::to_string(::getpid()) + ".csv"))
                               .string();
  std::filesystem::remove(fifo);
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  // No writer: an open() without O_NONBLOCK would never return.
  REQUIRE_THROWS_WITH(read_file(fifo), fifo +
                                           ": is a FIFO (named pipe): expected a regular file "
                                           "(or - for standard input)");
  std::filesystem::remove(fifo);
  REQUIRE_THROWS_WITH(read_file("/dev/null"),
                      "/dev/null: is a character device: expected a "
                      "regular file (or - for standard input)");
  REQUIRE_THROWS_WITH(read_file("/nonexistent/t.csv"),
                      "/nonexistent/t.csv: cannot open file (does it exist?)");
  // A regular file is read whole, and its limit holds.
  const std::string file = fifo + ".txt";
  std::ofstream(file) << "0123456789";
  CHECK(read_file(file) == "0123456789");
  REQUIRE_THROWS_WITH(read_file(file, 4), Catch::Contains(": 10 bytes: larger than the 4 bytes"));
  std::filesystem::remove(file);
}
