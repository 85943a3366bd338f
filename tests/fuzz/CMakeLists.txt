# libFuzzer harnesses, one per reader of untrusted input (tests/fuzz/harnesses.hpp). Built with
# clang by `scripts/run fuzz`, which compiles everything with
# -fsanitize=fuzzer-no-link,address,undefined; each harness links libFuzzer's main.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "PDILC_BUILD_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
endif()
foreach(harness trajectory_csv log_csv stage_toml axis_toml tuned_config tune_scenario)
  add_executable(fuzz_${harness} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${harness}.cpp)
  target_link_libraries(fuzz_${harness} PRIVATE pdilc::pdilc)
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
endforeach()
