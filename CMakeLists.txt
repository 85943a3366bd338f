cmake_minimum_required(VERSION 3.18)
project(pdilc VERSION 0.1.0 LANGUAGES C CXX)

# Every dependency comes from a Debian 12 package, found through its CMake config.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PDILC_BUILD_TESTS "Build the Catch2 test suite" ON)
option(PDILC_BUILD_BENCH "Build the Google Benchmark programs" ON)

find_package(Eigen3 3.3 REQUIRED CONFIG)
find_package(SUNDIALS 6 REQUIRED CONFIG)
find_package(Ceres REQUIRED CONFIG)
find_package(NLopt REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(toml11 REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(Spectra REQUIRED CONFIG)
find_package(Threads REQUIRED)

# The paper's stage is compiled in from the very TOML file users copy (plants/paper_stage.toml).
file(READ ${CMAKE_SOURCE_DIR}/plants/paper_stage.toml PDILC_PAPER_STAGE_TOML)
configure_file(${CMAKE_SOURCE_DIR}/plants/builtin_stage.cpp.in
               ${CMAKE_BINARY_DIR}/generated/builtin_stage.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS plants/paper_stage.toml)

file(GLOB PDILC_CORE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/src/pdilc/*.cpp
     ${CMAKE_SOURCE_DIR}/plants/*.cpp
     ${CMAKE_SOURCE_DIR}/identification/*.cpp
     ${CMAKE_SOURCE_DIR}/tuning/*.cpp
     ${CMAKE_SOURCE_DIR}/export/*.cpp)
add_library(pdilc_core STATIC ${PDILC_CORE_SOURCES} ${CMAKE_BINARY_DIR}/generated/builtin_stage.cpp)
add_library(pdilc::pdilc ALIAS pdilc_core)
target_compile_features(pdilc_core PUBLIC cxx_std_17)
target_include_directories(pdilc_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/src>
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>)
target_compile_options(pdilc_core PRIVATE -Wall -Wextra)
target_compile_definitions(pdilc_core PUBLIC PDILC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(pdilc_core PUBLIC
  Eigen3::Eigen SUNDIALS::cvode Ceres::ceres NLopt::nlopt toml11::toml11
  nlohmann_json::nlohmann_json Spectra::Spectra Threads::Threads)

file(GLOB PDILC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.cpp)
add_executable(pdilc ${PDILC_CLI_SOURCES})
target_compile_options(pdilc PRIVATE -Wall -Wextra)
target_link_libraries(pdilc PRIVATE pdilc_core CLI11::CLI11)

if(PDILC_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 2.13 REQUIRED CONFIG)
  include(Catch)
  # The CATCH_CONFIG_MAIN translation unit takes ~25 s to compile: it lives alone in its own
  # library so that editing a test never rebuilds it.
  add_library(pdilc_catch_main STATIC tests/catch_main.cpp)
  target_link_libraries(pdilc_catch_main PUBLIC Catch2::Catch2)
  file(GLOB_RECURSE PDILC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*_test.cpp)
  add_executable(pdilc_tests ${PDILC_TEST_SOURCES})
  target_compile_options(pdilc_tests PRIVATE -Wall -Wextra)
  target_link_libraries(pdilc_tests PRIVATE pdilc_core pdilc_catch_main)
  target_compile_definitions(pdilc_tests PRIVATE
    PDILC_CLI_PATH="$<TARGET_FILE:pdilc>" PDILC_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_dependencies(pdilc_tests pdilc)
  catch_discover_tests(pdilc_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

# Examples are built with everything else; the tests run them (tests/core/*example*).
file(GLOB PDILC_EXAMPLES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/examples/*.cpp)
foreach(example ${PDILC_EXAMPLES})
  get_filename_component(name ${example} NAME_WE)
  add_executable(example_${name} ${example})
  target_compile_options(example_${name} PRIVATE -Wall -Wextra)
  target_link_libraries(example_${name} PRIVATE pdilc_core)
  if(PDILC_BUILD_TESTS)
    add_dependencies(pdilc_tests example_${name})
  endif()
endforeach()

if(PDILC_BUILD_BENCH)
  find_package(benchmark REQUIRED CONFIG)
  file(GLOB PDILC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
  foreach(bench ${PDILC_BENCH_SOURCES})
    get_filename_component(name ${bench} NAME_WE)
    add_executable(${name} ${bench})
    target_compile_options(${name} PRIVATE -Wall -Wextra)
    target_link_libraries(${name} PRIVATE pdilc_core benchmark::benchmark)
  endforeach()
endif()
