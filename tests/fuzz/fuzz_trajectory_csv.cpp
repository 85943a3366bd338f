// libFuzzer entry point of the trajectory_csv harness (tests/fuzz/harnesses.hpp).
#include "harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pdilc::fuzz::trajectory_csv(data, size);
}
