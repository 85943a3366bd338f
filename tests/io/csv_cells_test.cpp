// What a CSV cell's message shows (F4, F6, F8): file, line and column, the cell quoted on one
// line (NUL and control bytes escaped, long cells shortened), and decimal numbers only.
#include <catch2/catch.hpp>
#include <string>

#include "pdilc/base/error.hpp"
#include "pdilc/io/csv.hpp"

using namespace pdilc;
using Catch::Contains;

namespace {

std::string csv_error(const std::string& cell) {
  const std::string text = "t,x,y\n0,0,0\n0.001," + cell + ",0\n";
  try {
    parse_numeric_csv(text, "c.csv", {"t", "x", "y"});
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

TEST_CASE("F4: a NUL byte in a cell is shown escaped, and the message goes on after it",
          "[io][csv][bad-input]") {
  // The message used to end at the NUL: "c.csv:3: column x: "0.0".
  const std::string msg =
      csv_error(std::string("0.0\0"
                            "03",
                            6));
  CHECK(msg == "c.csv:3: column x: \"0.0\\x0003\" is not a number");
  CHECK(msg.find('\0') == std::string::npos);
  CHECK(csv_error("1\x1b[2J") == "c.csv:3: column x: \"1\\x1B[2J\" is not a number");
}

TEST_CASE("F6: a cell of 100 000 digits is quoted by its first 40 bytes and its length",
          "[io][csv][bad-input]") {
  const std::string msg = csv_error(std::string(100000, '9'));
  CHECK(msg == "c.csv:3: column x: \"" + std::string(40, '9') +
                   "...\" (100000 bytes): expected a finite number (a double reaches 1.8e308)");
  CHECK(csv_error(std::string(300, 'a')).size() < 120);
}

TEST_CASE("F8: hexadecimal, inf and nan are refused in CSV numbers, decimals are read",
          "[io][csv][bad-input]") {
  CHECK(csv_error("0x1f") ==
        "c.csv:3: column x: \"0x1f\" is not a decimal number (hexadecimal and other forms are "
        "not accepted)");
  CHECK(csv_error("0X1P4") ==
        "c.csv:3: column x: \"0X1P4\" is not a decimal number (hexadecimal and other forms are "
        "not accepted)");
  CHECK(csv_error("inf") == "c.csv:3: column x: \"inf\": expected a finite number");
  CHECK(csv_error("-Infinity") == "c.csv:3: column x: \"-Infinity\": expected a finite number");
  CHECK(csv_error("nan") == "c.csv:3: column x: \"nan\": expected a finite number");
  CHECK(csv_error("nan(0x1)") == "c.csv:3: column x: \"nan(0x1)\": expected a finite number");
  CHECK(csv_error("1e400") ==
        "c.csv:3: column x: \"1e400\": expected a finite number (a double reaches 1.8e308)");
  CHECK_THAT(csv_error("1.5."), Contains("\"1.5.\" is not a number"));
  CHECK_THAT(csv_error("e5"), Contains("\"e5\" is not a number"));
  CHECK_THAT(csv_error("1e"), Contains("\"1e\" is not a number"));
  CHECK_THAT(csv_error("."), Contains("\".\" is not a number"));
  // Every decimal form is read as strtod reads it.
  const auto csv =
      parse_numeric_csv("t,x,y\n0,-1.5,+2\n.5,3.,1E-3\n1e+2,-0.0,007\n", "d.csv", {"t", "x", "y"});
  CHECK(csv.columns[0] == std::vector<double>{0.0, 0.5, 100.0});
  CHECK(csv.columns[1] == std::vector<double>{-1.5, 3.0, -0.0});
  CHECK(csv.columns[2] == std::vector<double>{2.0, 1e-3, 7.0});
}
