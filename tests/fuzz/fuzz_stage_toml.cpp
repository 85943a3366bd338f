// libFuzzer entry point of the stage_toml harness (tests/fuzz/harnesses.hpp).
#include "harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return pdilc::fuzz::stage_toml(data, size);
}
