// libFuzzer target: the .safetensors model reader (`model import`).
#include "tests/fuzz/fuzz_bodies.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bc::fuzz::FuzzModelFile(data, size);
  return 0;
}
