#include "reports/format.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "tests/reports/fixture.hpp"

namespace bc::reports {
namespace {

std::string Golden(const std::string& name, const std::string& actual) {
  const std::string path = std::string(BC_TEST_DATA_DIR) + "/reports/" + name;
  if (std::getenv("BC_UPDATE_GOLDEN") != nullptr) {
    std::ofstream(path, std::ios::binary) << actual;
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Case {
  const char* file;
  Format format;
  Section section;
};

// Names the case in test listings (instead of a byte dump).
void PrintTo(const Case& c, std::ostream* os) { *os << c.file; }

class ReportGolden : public ::testing::TestWithParam<Case> {};

TEST_P(ReportGolden, MatchesGoldenFile) {
  const Case c = GetParam();
  const std::string actual = RenderReport(testing::ReportFixture(), c.format, c.section);
  EXPECT_EQ(actual, Golden(c.file, actual)) << "regenerate with BC_UPDATE_GOLDEN=1 if intended";
}

INSTANTIATE_TEST_SUITE_P(Formats, ReportGolden,
                         ::testing::Values(Case{"report.txt", Format::kTable, Section::kAll},
                                           Case{"report.md", Format::kMarkdown, Section::kAll},
                                           Case{"table1.csv", Format::kCsv, Section::kTable1},
                                           Case{"table1.tex", Format::kLatex, Section::kTable1},
                                           Case{"report.tex", Format::kLatex, Section::kAll},
                                           Case{"generalisation.csv", Format::kCsv,
                                                Section::kGeneralisation},
                                           Case{"wilson.csv", Format::kCsv, Section::kWilson},
                                           Case{"trials.csv", Format::kCsv, Section::kTrials}),
                         [](const auto& info) {
                           std::string n = info.param.file;
                           for (char& ch : n) {
                             if (ch == '.') ch = '_';
                           }
                           return n;
                         });

TEST(Table1, AggregatesSeedsAndCountsOnlyDemonstratedPlacements) {
  const auto rows = BuildTable1(testing::ReportFixture());
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].demo_count, 4);
  EXPECT_EQ(rows[1].delta.models, 2);
  EXPECT_NEAR(*rows[1].delta.train_mse, 5.23e-3, 1e-12);
  EXPECT_EQ(rows[1].delta.success.successes, 4);  // 2 seeds x left/right; offsets excluded
  EXPECT_EQ(rows[1].delta.success.trials, 4);
  EXPECT_EQ(rows[1].position.success.successes, 0);
  EXPECT_EQ(rows[1].position.success.trials, 2);
}

TEST(Table1, WilsonIntervalMatchesClosedForm) {
  SuccessCount s{5, 5};
  EXPECT_NEAR(s.WilsonLow(), 0.5655, 1e-4);  // 5/5: [0.566, 1]
  EXPECT_NEAR(s.WilsonHigh(), 1.0, 1e-12);
  SuccessCount h{5, 10};
  EXPECT_NEAR(h.WilsonLow(), 0.2366, 1e-4);
  EXPECT_NEAR(h.WilsonHigh(), 0.7634, 1e-4);
  SuccessCount z{0, 5};
  EXPECT_NEAR(z.WilsonLow(), 0.0, 1e-12);
  EXPECT_NEAR(z.WilsonHigh(), 0.4345, 1e-4);
}

TEST(Table1, LatexHasThePapersColumnLayout) {
  const std::string tex = RenderReport(testing::ReportFixture(), Format::kLatex, Section::kTable1);
  EXPECT_NE(tex.find("\\begin{tabular}{c rr c rr c}"), std::string::npos);
  EXPECT_NE(tex.find("\\cmidrule(lr){2-4} \\cmidrule(lr){5-7}"), std::string::npos);
  EXPECT_NE(tex.find("2 & 5.16 & 6.22 & 0/2 & 17.13 & 157.48 & 0/2 \\\\"), std::string::npos);
}

TEST(Generalisation, OnlyIntermediateOffsets) {
  const auto rows = BuildGeneralisation(testing::ReportFixture());
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_DOUBLE_EQ(rows[0].offset, -0.5);
  EXPECT_EQ(rows[0].delta.success.successes, 1);
  EXPECT_NEAR(*rows[0].position.mean_abs_final_dx, 14.0, 1e-12);
}

}  // namespace
}  // namespace bc::reports
