// The code version stored with every model and trial, and printed by
// --version, is the commit the binary was built from: made at every build
// (cmake/GitVersion.cmake), not when the build folder was configured (a
// folder configured at one commit and rebuilt after the next used to store
// the old one).
#include <gtest/gtest.h>

#include <string>

#include "app/services/provenance.hpp"
#include "tests/app/cli/cli_run.hpp"

namespace bc::app {
namespace {

/// "57a344d" of "57a344d-dirty" (a test run may follow an edit).
std::string Commit(std::string v) {
  while (!v.empty() && (v.back() == '\n' || v.back() == ')')) v.pop_back();
  if (const auto dirty = v.find("-dirty"); dirty != std::string::npos) v.erase(dirty);
  return v.substr(v.find_last_of(" +(") + 1);
}

TEST(CodeVersion, IsTheCommitTheBinaryWasBuiltFrom) {
  const std::filesystem::path source =
      std::filesystem::path(bc::testing::TestDataDir()).parent_path().parent_path();
  const auto git = bc::testing::RunShell("cd '" + source.string() +
                                         "' && git describe --always --dirty --tags 2>/dev/null");
  if (git.code != 0 || git.out.empty()) GTEST_SKIP() << "the source is not a git checkout";
  const auto version = bc::testing::Bcstation("--version");
  ASSERT_EQ(version.code, 0) << version.out;
  EXPECT_EQ(Commit(version.out), Commit(git.out)) << version.out << " vs " << git.out;
  EXPECT_EQ(Commit(CodeVersion()), Commit(git.out)) << CodeVersion();
}

}  // namespace
}  // namespace bc::app
