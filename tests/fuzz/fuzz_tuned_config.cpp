// libFuzzer entry point of the tuned_config harness (tests/fuzz/harnesses.hpp).
#include "harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pdilc::fuzz::tuned_config(data, size);
}
