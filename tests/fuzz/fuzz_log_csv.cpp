// libFuzzer entry point of the log_csv harness (tests/fuzz/harnesses.hpp).
#include "harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pdilc::fuzz::log_csv(data, size);
}
