// libFuzzer target: opening a store file, reading every record, migrating it.
#include "tests/fuzz/fuzz_bodies.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bc::fuzz::FuzzStoreOpen(data, size);
  return 0;
}
