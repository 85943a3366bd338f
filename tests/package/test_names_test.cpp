// Every test case's name must reach CTest whole. catch_discover_tests hands the names to CMake
// as lists inside bracket arguments: a ';' splits a name into several "tests", a ']' ends the
// bracket early and swallows the names after it into one, and a leading '-' is read by the test
// binary as an option. Such a CTest entry runs a filter that matches nothing, and passes.
#include <catch2/catch.hpp>
#include <string>

TEST_CASE("every test name survives CTest's discovery", "[package]") {
  const auto& tests = Catch::getRegistryHub().getTestCaseRegistry().getAllTests();
  REQUIRE(tests.size() > 100);
  for (const auto& t : tests) {
    const std::string& name = t.getTestCaseInfo().name;
    INFO("test name: " << name);
    CHECK(name.find_first_of(";[]") == std::string::npos);
    CHECK(name.rfind("-", 0) == std::string::npos);
  }
}
