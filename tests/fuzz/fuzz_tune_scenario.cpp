// libFuzzer entry point of the tune_scenario harness (tests/fuzz/harnesses.hpp).
#include "harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pdilc::fuzz::tune_scenario(data, size);
}
