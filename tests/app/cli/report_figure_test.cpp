// `bcstation report --figure ...` through the real binary: the refusals are
// one line and a non-zero exit, and a figure file goes through the output
// helper (never overwritten without --force).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "db/store.hpp"
#include "tests/app/cli/cli_run.hpp"

namespace {

using bc::testing::Lines;
using bc::testing::RunResult;
using bc::testing::Slurp;

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

class ReportFigureCli : public bc::testing::CliFixture {
 protected:
  ReportFigureCli() : CliFixture("report-figure-cli") {}
  void SetUp() override {
    CliFixture::SetUp();
    bc::db::Store store(db_);  // an empty store
  }
  RunResult Report(const std::string& args) {
    return bc::testing::Bcstation("report " + args + " --db " + db_);
  }
};

TEST_F(ReportFigureCli, RefusesMixedOrIncompleteOptionsInOneLine) {
  const struct {
    std::string args, says;
  } cases[] = {
      {"--figure success --table wilson", "exclusive"},
      {"--figure success --format csv", "pgfplots, svg or png"},
      {"--figure mse --format latex", "pgfplots, svg or png"},
      {"--format pgfplots", "--figure"},
      {"--format png -o x.png", "--figure"},
      {"--figure success --format png", "-o FILE"},
      {"--figure success --format svg", "-o FILE"},
      {"--figure histogram", "mse, success, behaviour or curves"},
      {"--figure behaviour --paper", "--paper only with --figure mse or success"},
      {"--figure mse --models 3", "--models only with --figure curves"},
      {"--paper", "--paper only with --figure"},
      {"--figure curves --models 0", "--models"},
      {"--figure mse --size huge", "use column (3.5 in) or page (7.16 in)"},
      {"--table paper --size page", "--size only with --figure"},
      {"--card --size page", "leave out"},
  };
  for (const auto& c : cases) {
    const RunResult r = Report(c.args);
    EXPECT_NE(r.code, 0) << c.args << ": " << r.out;
    EXPECT_EQ(Lines(r.out), 1) << c.args << ": " << r.out;
    EXPECT_TRUE(Has(r.out, c.says)) << c.args << ": " << r.out;
  }
}

TEST_F(ReportFigureCli, NoDataIsOneLineAndNoFile) {
  const std::string png = (dir_ / "fig.png").string();
  for (const std::string kind : {"mse", "success", "behaviour", "curves"}) {
    const RunResult r = Report("--figure " + kind + " --format png -o " + png);
    EXPECT_NE(r.code, 0) << kind << ": " << r.out;
    EXPECT_EQ(Lines(r.out), 1) << kind << ": " << r.out;
    EXPECT_TRUE(Has(r.out, "figure " + kind)) << r.out;
    EXPECT_FALSE(std::filesystem::exists(png)) << kind;
  }
  for (const auto& e : std::filesystem::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().rfind("store.db", 0), 0u)
        << "no temporary left behind: " << e.path();
  }
}

TEST_F(ReportFigureCli, ExistingFileIsKeptWithoutForce) {
  const std::filesystem::path keep = dir_ / "keep.svg";
  std::ofstream(keep) << "mine";
  const RunResult r = Report("--figure success --format svg -o " + keep.string());
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  EXPECT_EQ(Slurp(keep), "mine");
}

TEST_F(ReportFigureCli, UnwritableFolderIsOneLine) {
  const RunResult r = Report("--figure success --format png -o /nonexistent-dir/fig.png");
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_EQ(Lines(r.out), 1) << r.out;
}

}  // namespace
