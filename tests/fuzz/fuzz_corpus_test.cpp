// Every file of the fuzz corpora (tests/data/fuzz/<target>/) replayed through
// the fuzz bodies: what the fuzzer once found stays a test in every build.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "tests/fuzz/fuzz_bodies.hpp"
#include "tests/test_paths.hpp"

namespace {

std::vector<std::filesystem::path> Corpus(const char* target) {
  std::vector<std::filesystem::path> out;
  const std::filesystem::path dir = std::filesystem::path(bc::testing::TestDataDir()) / "fuzz" / target;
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

TEST(FuzzCorpus, ImportReaderRefusesOrAcceptsEveryCorpusFile) {
  Replay("import", bc::fuzz::FuzzImport);
}

TEST(FuzzCorpus, ShardMergeRefusesOrAcceptsEveryCorpusFile) {
  Replay("merge", bc::fuzz::FuzzMerge);
}

// The seeds reach the merge's far end: the done shard merges and checks
// healthy, the edited ones are refused, so the fuzzer starts from both.
TEST(FuzzCorpus, MergeSeedsAreMergedOrRefusedAsMade) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(bc::testing::TestDataDir()) / "fuzz" / "merge";
  const std::string main = (fs::temp_directory_path() /
                            ("bc-merge-seeds-" + std::to_string(::getpid()) + ".db")).string();
  const bc::fuzz::MergeRules rules;
  auto merge = [&](const char* seed) {
    bc::fuzz::MakeMergeMain(main);
    bc::db::Store store = bc::db::Store::OpenForWriting(main, bc::db::Store::IfMissing::kRefuse);
    const auto merged = store.MergeShards({(dir / seed).string()}, rules);
    const bc::db::CheckReport check = store.Check(&rules);
    EXPECT_TRUE(check.healthy) << (check.problems.empty() ? "" : check.problems.front());
    return merged.front();
  };
  const bc::db::ShardMerge done = merge("seed_done.db");
  EXPECT_EQ(done.models, 1);
  EXPECT_EQ(done.trials, 2);
  EXPECT_EQ(merge("seed_unfinished.db").models, 0);
  EXPECT_THROW(merge("seed_flipped_trial.db"), bc::db::StoreError);
  EXPECT_THROW(merge("seed_index_dropped.db"), bc::db::StoreError);
  bc::fuzz::RemoveStore(main);
}

// Writes the merge target's seed corpus (a done shard, an unfinished one and
// edited ones) into tests/data/fuzz/merge/:
//   fuzz_corpus_tests --gtest_also_run_disabled_tests --gtest_filter='*WriteMergeSeeds'
TEST(FuzzCorpus, DISABLED_WriteMergeSeeds) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(bc::testing::TestDataDir()) / "fuzz" / "merge";
  fs::create_directories(dir);
  const std::string main = (fs::temp_directory_path() / "bc-merge-seed-main.db").string();
  bc::fuzz::MakeMergeMain(main);
  const std::pair<const char*, std::pair<bool, const char*>> seeds[] = {
      {"seed_done.db", {true, ""}},
      {"seed_unfinished.db", {false, ""}},
      {"seed_flipped_trial.db", {true, "UPDATE trials SET outcome = 'failure', reason = "
                                       "'no_closure' WHERE outcome = 'success'"}},
      {"seed_index_dropped.db", {true, "DROP INDEX models_one_per_cell"}},
  };
  for (const auto& [name, how] : seeds) {
    bc::fuzz::MakeMergeShard(main, (dir / name).string(), how.first, how.second);
  }
  bc::fuzz::RemoveStore(main);
  bc::fuzz::FuzzMerge(nullptr, 0);
}

}  // namespace
