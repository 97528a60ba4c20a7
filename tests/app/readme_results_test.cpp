// The README's "Results in the simulator" quotes tables; each must be what
// `report` printed of the stored sweeps, kept in docs/results/ by
// tools/results.sh. A quoted block passes when its lines appear, in order,
// in one of those files (a block may leave rows out, never change one), so
// an edited number, or a table left behind when the results are made
// again, fails here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/test_paths.hpp"

namespace bc {
namespace {

std::filesystem::path SourceRoot() {
  return std::filesystem::path(bc::testing::TestDataDir()).parent_path().parent_path();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The fenced blocks of the README's results section.
std::vector<std::vector<std::string>> QuotedBlocks() {
  const std::vector<std::string> readme = Lines(Slurp(SourceRoot() / "README.md"));
  std::vector<std::vector<std::string>> blocks;
  bool in_section = false, in_block = false;
  for (const std::string& line : readme) {
    if (line.rfind("## ", 0) == 0) in_section = line == "## Results in the simulator";
    if (!in_section) continue;
    if (line.rfind("```", 0) == 0) {
      in_block = !in_block;
      if (in_block) blocks.emplace_back();
      continue;
    }
    if (in_block) blocks.back().push_back(line);
  }
  return blocks;
}

bool InOrder(const std::vector<std::string>& block, const std::vector<std::string>& file) {
  std::size_t at = 0;
  for (const std::string& line : file) {
    if (at < block.size() && line == block[at]) ++at;
  }
  return at == block.size();
}

TEST(ReadmeResults, EveryQuotedTableIsWhatReportPrintedOfTheStoredSweeps) {
  const std::vector<std::vector<std::string>> blocks = QuotedBlocks();
  ASSERT_GE(blocks.size(), 6u) << "the results section quotes its tables";
  std::vector<std::vector<std::string>> files;
  for (const auto& entry : std::filesystem::directory_iterator(SourceRoot() / "docs/results")) {
    if (entry.path().extension() == ".txt") files.push_back(Lines(Slurp(entry.path())));
  }
  ASSERT_FALSE(files.empty());
  for (const auto& block : blocks) {
    ASSERT_GE(block.size(), 3u) << "a header, its rule and a row at least";
    bool found = false;
    for (const auto& file : files) found = found || InOrder(block, file);
    EXPECT_TRUE(found) << "not in docs/results/*.txt as report printed it:\n"
                       << block[0] << "\n"
                       << block[2];
  }
}

}  // namespace
}  // namespace bc
