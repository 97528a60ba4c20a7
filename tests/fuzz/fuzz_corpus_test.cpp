// Every file of the fuzz corpora (tests/data/fuzz/<target>/) replayed through
// the fuzz bodies: what the fuzzer once found stays a test in every build.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "tests/fuzz/fuzz_bodies.hpp"

namespace {

std::vector<std::filesystem::path> Corpus(const char* target) {
  std::vector<std::filesystem::path> out;
  const std::filesystem::path dir = std::filesystem::path(BC_TEST_DATA_DIR) / "fuzz" / target;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.is_regular_file()) out.push_back(e.path());
  }
  return out;
}

std::vector<std::uint8_t> Bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <typename Body>
void Replay(const char* target, Body body) {
  const auto files = Corpus(target);
  ASSERT_FALSE(files.empty()) << "no corpus for " << target;
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    const auto bytes = Bytes(f);
    EXPECT_NO_THROW(body(bytes.data(), bytes.size()));
  }
}

TEST(FuzzCorpus, ModelFileReaderRefusesOrAcceptsEveryCorpusFile) {
  Replay("model_file", bc::fuzz::FuzzModelFile);
}

TEST(FuzzCorpus, StoreOpenerRefusesOrAcceptsEveryCorpusFile) {
  Replay("store_open", bc::fuzz::FuzzStoreOpen);
}

}  // namespace
