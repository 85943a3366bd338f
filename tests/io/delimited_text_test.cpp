// The one tokeniser behind pdilc's tables and the one reader of numbers typed by users, against
// cells written by hand.
#include "pdilc/io/delimited_text.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/io/csv.hpp"

using namespace pdilc;
using Catch::Contains;
using V = std::vector<std::string>;

TEST_CASE("cells: trimmed, a trailing delimiter is an empty cell, quotes only when asked",
          "[io][csv]") {
  CHECK(trim_blanks(" \t a b\r") == "a b");
  CHECK(trim_blanks(" \t\r") == "");
  CHECK(split_cells(" t , x ,y\r", ',') == V{"t", "x", "y"});
  CHECK(split_cells("1,2,", ',') == V{"1", "2", ""});
  CHECK(split_cells("1;;3", ';') == V{"1", "", "3"});
  CHECK(split_cells("\"t\",\"u\",\"y\"", ',') == V{"\"t\"", "\"u\"", "\"y\""});
  CHECK(split_cells("\"t\", \"u\" ,\"y\"", ',', true) == V{"t", "u", "y"});
  CHECK(split_cells("\"", ',', true) == V{"\""});  // a lone quote is a cell, not an empty one
  CHECK(join_cells({"t", "x", "y"}) == "t,x,y");
}

TEST_CASE("delimiter: the one the header uses most, tab before ',' before ','", "[io][csv]") {
  CHECK(detect_delimiter("t,u,y") == ',');
  CHECK(detect_delimiter("t;u;y") == ';');
  CHECK(detect_delimiter("t\tu\ty") == '\t');
  CHECK(detect_delimiter("t;u,v;y") == ';');
  CHECK(detect_delimiter("t\tu;y") == '\t');  // a tie goes to tab
  CHECK(detect_delimiter("position") == ',');
  CHECK(delimiter_name('\t') == "tab");
  CHECK(delimiter_name(';') == "';'");
  CHECK(without_byte_order_mark("\xEF\xBB\xBFt,x") == "t,x");
  CHECK(without_byte_order_mark("t,x") == "t,x");
}

TEST_CASE("numbers from text: the whole text or nothing, non-finite ones named as such",
          "[io][number]") {
  CHECK(number_from_text("1.5e-3") == Approx(1.5e-3).epsilon(0));
  CHECK(number_from_text("-2") == -2.0);
  CHECK(number_from_text("+0.25") == 0.25);
  CHECK_FALSE(number_from_text(""));
  CHECK_FALSE(number_from_text("1.5x"));
  CHECK_FALSE(number_from_text("1.5 "));
  CHECK_FALSE(number_from_text(" 1.5"));
  CHECK_FALSE(number_from_text("x"));
  REQUIRE(number_from_text("inf"));
  CHECK(std::isinf(*number_from_text("inf")));
  CHECK(std::isnan(*number_from_text("nan")));
  CHECK_FALSE(finite_number_from_text("inf"));
  CHECK_FALSE(finite_number_from_text("nan"));
  CHECK_FALSE(finite_number_from_text("1e400"));  // overflows to inf
  CHECK(finite_number_from_text("1e300") == 1e300);
}

TEST_CASE("a trajectory CSV with a byte-order mark and CRLF lines reads like a clean one",
          "[io][csv]") {
  const auto clean = parse_numeric_csv("t,x,y\n0,1,2\n0.001,3,4\n", "clean.csv", {"t", "x", "y"});
  const auto messy = parse_numeric_csv("\xEF\xBB\xBFt, x ,y\r\n0,1,2\r\n0.001,3,4\r\n", "messy.csv",
                                       {"t", "x", "y"});
  CHECK(messy.columns == clean.columns);
  CHECK(messy.lines == clean.lines);
  CHECK_THROWS_WITH(parse_numeric_csv("t,x,y\n0,1,2,\n", "bad.csv", {"t", "x", "y"}),
                    Contains("bad.csv:2: 4 fields: expected 3 (t,x,y)"));
  CHECK_THROWS_WITH(parse_numeric_csv("t,x,y\n0,1e999,2\n", "bad.csv", {"t", "x", "y"}),
                    Contains("bad.csv:2: column x: \"1e999\": expected a finite number"));
  CHECK_THROWS_WITH(parse_numeric_csv("t,x,y\n0,1 2,2\n", "bad.csv", {"t", "x", "y"}),
                    Contains("bad.csv:2: column x: \"1 2\" is not a number"));
}
