#include "reports/format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "tests/reports/fixture.hpp"
#include "tests/reports/golden.hpp"

namespace bc::reports {
namespace {

using testing::Golden;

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
                                           Case{"trials.csv", Format::kCsv, Section::kTrials},
                                           Case{"reasons.txt", Format::kTable, Section::kReasons},
                                           Case{"reasons.tex", Format::kLatex, Section::kReasons}),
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

// The fixture plus trials that were stopped, not judged: an abort and an
// e-stop of the 2-demo delta model at the left, an abort of the 4-demo
// position model at +0.50 (whose final pose must not enter |dx|).
ReportData WithStoppedTrials() {
  ReportData d = testing::ReportFixture();
  auto stopped = [&](std::int64_t model_id, double offset, TrialOutcome o, double dx) {
    TrialInfo t;
    t.id = 100 + static_cast<std::int64_t>(d.trials.size());
    t.model_id = model_id;
    t.offset = offset;
    t.placement = PlacementLabel(offset);
    t.outcome = o;
    t.reason = o == TrialOutcome::kEstopped ? FailureReason::kEstop : FailureReason::kAborted;
    d.trials.push_back(t);
    d.final_centre_dx[t.id] = dx;
  };
  stopped(1, -1.0, TrialOutcome::kAborted, 30.0);
  stopped(1, -1.0, TrialOutcome::kEstopped, 30.0);
  stopped(5, 0.5, TrialOutcome::kAborted, 99.0);
  TrialInfo running;
  running.id = 999;
  running.model_id = 1;
  running.offset = 1.0;
  running.outcome = TrialOutcome::kRunning;
  d.trials.push_back(running);
  return d;
}

TEST(Table1, AbortedAndEstoppedTrialsAreNotCountedButListed) {
  const ReportData d = WithStoppedTrials();
  const auto rows = BuildTable1(d);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].delta.success.successes, 0);
  EXPECT_EQ(rows[0].delta.success.trials, 2);  // as without the stopped trials
  EXPECT_EQ(rows[0].delta.success.aborted, 1);
  EXPECT_EQ(rows[0].delta.success.estopped, 1);
  EXPECT_EQ(rows[0].delta.success.Excluded(), "1 aborted, 1 e-stopped");
  EXPECT_EQ(rows[0].position.success.Excluded(), "");
  const std::string note =
      "Aborted and e-stopped trials are not counted in k/n (2 demos delta: 1 aborted, 1 "
      "e-stopped).";
  const std::string table = RenderTable1(rows, Format::kTable);
  EXPECT_NE(table.find("0/2"), std::string::npos);
  EXPECT_NE(table.find(note), std::string::npos) << table;
  EXPECT_NE(RenderWilson(rows, Format::kMarkdown).find(note), std::string::npos);
  EXPECT_NE(RenderTable1(rows, Format::kLatex).find(note + "}"), std::string::npos);
  EXPECT_EQ(RenderTable1(rows, Format::kCsv),
            RenderTable1(BuildTable1(testing::ReportFixture()), Format::kCsv));
  // Nothing stopped, nothing said.
  EXPECT_EQ(RenderTable1(BuildTable1(testing::ReportFixture()), Format::kTable).find("not counted"),
            std::string::npos);
}

TEST(Generalisation, StoppedTrialsAreNotCountedAndKeepTheirPoseOutOfDx) {
  const auto rows = BuildGeneralisation(WithStoppedTrials());
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_DOUBLE_EQ(rows[1].offset, 0.5);
  EXPECT_EQ(rows[1].position.success.trials, 1);
  EXPECT_EQ(rows[1].position.success.aborted, 1);
  EXPECT_NEAR(*rows[1].position.mean_abs_final_dx, 14.0, 1e-12);
  EXPECT_NE(RenderGeneralisation(rows, Format::kTable)
                .find("not counted in k/n (4 demos at +0.50 position: 1 aborted)"),
            std::string::npos);
}

// Two models of 2 demos (one left demo ending at base -0.4, one right at
// +0.4); trials with metrics at the demonstrated placements and at +0.50.
ReportData WithBehaviour() {
  ReportData d;
  for (int id : {1, 2}) {
    ModelRecord m;
    m.id = id;
    m.rep = id == 1 ? ActionRep::kDelta : ActionRep::kPosition;
    m.train_demo_ids = {10, 11};
    d.models.push_back(m);
  }
  d.demo_ends[10] = {-1.0, -0.4};
  d.demo_ends[11] = {1.0, 0.4};
  std::int64_t next = 1;
  auto trial = [&](std::int64_t model, double offset, TrialOutcome o, BehaviourMetrics b) {
    TrialInfo t;
    t.id = next++;
    t.model_id = model;
    t.offset = offset;
    t.outcome = o;
    t.behaviour = b;
    d.trials.push_back(t);
  };
  trial(1, -1.0, TrialOutcome::kSuccess, {2.0, 0.4, 0.05, 0, -0.4});
  trial(1, 1.0, TrialOutcome::kSuccess, {3.0, 0.6, 0.07, 1, 0.4});
  trial(2, -1.0, TrialOutcome::kFailure, {std::nullopt, 1.2, 0.3, 4, -0.5});
  trial(1, 0.5, TrialOutcome::kFailure, {4.0, 0.2, 0.05, 0, 0.2});           // ends at 0.75
  trial(2, 0.5, TrialOutcome::kFailure, {std::nullopt, 0.9, 0.3, 3, 0.38});  // at 0.975
  trial(2, 0.5, TrialOutcome::kAborted, {std::nullopt, 9.0, 9.0, 9, 0.0});   // not counted
  return d;
}

TEST(Behaviour, AveragesScoredTrialsPerPlacementAndPlacesTheEndBetweenTheDemos) {
  const auto rows = BuildBehaviour(WithBehaviour());
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_FALSE(rows[0].offset);  // left and right together
  EXPECT_EQ(rows[0].delta.trials, 2);
  EXPECT_EQ(rows[0].delta.centred, 2);
  EXPECT_DOUBLE_EQ(*rows[0].delta.time_to_centre_s, 2.5);
  EXPECT_DOUBLE_EQ(*rows[0].delta.base_path_rad, 0.5);
  EXPECT_DOUBLE_EQ(*rows[0].delta.overshoots, 0.5);
  EXPECT_FALSE(rows[0].delta.between);  // only at intermediate placements
  EXPECT_EQ(rows[0].position.centred, 0);
  EXPECT_FALSE(rows[0].position.time_to_centre_s);
  ASSERT_TRUE(rows[1].offset);
  EXPECT_DOUBLE_EQ(*rows[1].offset, 0.5);
  EXPECT_NEAR(*rows[1].delta.between, 0.75, 1e-12);
  EXPECT_DOUBLE_EQ(*rows[1].delta.near_demonstrated, 0.0);
  EXPECT_EQ(rows[1].position.trials, 1);  // the aborted one is left out
  EXPECT_NEAR(*rows[1].position.between, 0.975, 1e-12);
  EXPECT_DOUBLE_EQ(*rows[1].position.near_demonstrated, 1.0);
  const std::string csv = RenderBehaviour(rows, Format::kCsv);
  EXPECT_NE(csv.find("2,+0.50,position,1,0,-,0.900,0.300,3.0,0.97,100%"), std::string::npos) << csv;
  EXPECT_NE(RenderReport(WithBehaviour(), Format::kTable).find("Behaviour of the scored trials"),
            std::string::npos);
}

TEST(PaperComparison, FisherExactMatchesHandComputedTables) {
  // 0/5 vs 5/5: only the two extreme tables, each 1/C(10,5) = 1/252.
  EXPECT_NEAR(FisherExactP(0, 5, 5, 5), 2.0 / 252.0, 1e-12);
  EXPECT_NEAR(FisherExactP(3, 5, 3, 5), 1.0, 1e-12);
  // 19/20 vs 5/5: P(x=19) = C(20,19) C(5,5) / C(25,24) = 20/25; x=20 gives 5/25.
  EXPECT_NEAR(FisherExactP(19, 20, 5, 5), 1.0, 1e-12);
  // 10/20 vs 5/5: P(x) = C(20,x) C(5,15-x) / C(25,15); the tables as or
  // less likely than x=10 are x=10 and x=15.
  // C(20,10) = 184756, C(20,15) = 15504, C(25,15) = 3268760.
  EXPECT_NEAR(FisherExactP(10, 20, 5, 5), (184756.0 + 15504.0) / 3268760.0, 1e-9);
}

// The comparison states its p-value and what five paper trials can resolve,
// never "agrees". 20/20 here: a paper 4/5 leaves one failure among 25
// trials, in the paper's five with probability 5/25 = 0.2 (not rejected); a
// paper 3/5 puts both failures there with probability C(5,2)/C(25,2) = 1/30
// (rejected), a difference of 0.40. 1/2 here: no k/5 is rejected.
TEST(PaperComparison, StatesPAndTheSmallestDifferenceFivePaperTrialsResolve) {
  EXPECT_NEAR(*PaperP(SuccessCount{20, 20}, 4, 5), 0.2, 1e-12);
  EXPECT_NEAR(*PaperP(SuccessCount{20, 20}, 3, 5), 1.0 / 30.0, 1e-12);
  EXPECT_NEAR(*SmallestRejectedDifference(SuccessCount{20, 20}, 5), 0.40, 1e-12);
  EXPECT_EQ(SmallestRejectedDifference(SuccessCount{1, 2}, 5), std::nullopt);
  EXPECT_EQ(PaperP(SuccessCount{}, 5, 5), std::nullopt);
  EXPECT_EQ(SmallestRejectedDifference(SuccessCount{}, 5), std::nullopt);
  EXPECT_EQ(PaperRowFor(16)->position_test, 30.52);
  EXPECT_EQ(PaperRowFor(3), nullptr);
}

TEST(PaperComparison, EveryDemoCountOfEitherTableSideBySide) {
  auto rows = BuildTable1(testing::ReportFixture());
  rows[0].delta.success = SuccessCount{20, 20};  // 2 demos: the paper has 0/5
  rows[0].delta.low = 0.84;
  rows[0].delta.high = 1.0;
  const std::string csv = RenderPaperComparison(rows, Format::kCsv);
  // 20/20 against 0/5 is resolved (p < 0.001; a paper 3/5 would already
  // differ); 0/2 against 0/5 has p = 1 and could only show a paper 5/5.
  EXPECT_NE(csv.find("2,6.22,6.22,0/5,\"20/20 [0.84, 1.00]\",<0.001,>=0.40,157.48,157.48,0/5,"
                     "\"0/2 [0.00, 0.66]\",1.000,>=1.00\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find("64,5.54,-,5/5,-,-,-,12.80,-,5/5,-,-,-\n"), std::string::npos) << csv;
  EXPECT_EQ(csv.find("agrees"), std::string::npos) << csv;
  const std::string tex = RenderPaperComparison(rows, Format::kLatex);
  EXPECT_NE(tex.find("A large p is not agreement"), std::string::npos) << tex;
}

TEST(SeedSummary, MeanSampleSdAndRangeOverTheSeedsOfACell) {
  ReportData d = testing::ReportFixture();
  // A second seed of position@4 that succeeds once at each placement.
  ModelRecord extra = d.models[4];
  extra.id = 6;
  extra.hyper.seed = 1;
  extra.test_mse.overall = 191.08e-3;
  d.models.push_back(extra);
  for (double off : {-1.0, 1.0}) {
    TrialInfo t;
    t.id = 50 + static_cast<int>(off);
    t.model_id = 6;
    t.offset = off;
    t.outcome = off < 0 ? TrialOutcome::kSuccess : TrialOutcome::kFailure;
    d.trials.push_back(t);
  }
  const auto rows = BuildSeedSummary(d);
  ASSERT_EQ(rows.size(), 2u);
  const SeedCell& delta = rows[1].delta;
  EXPECT_EQ(delta.seeds, 2);
  EXPECT_NEAR(*delta.train_mse.mean, 5.23e-3, 1e-12);
  EXPECT_NEAR(*delta.train_mse.sd, std::sqrt(2 * 0.03e-3 * 0.03e-3), 1e-12);
  EXPECT_NEAR(*delta.success_rate.mean, 1.0, 1e-12);
  const SeedCell& position = rows[1].position;
  EXPECT_EQ(position.seeds, 2);
  EXPECT_NEAR(*position.success_rate.mean, 0.25, 1e-12);  // 0/2 and 1/2
  EXPECT_NEAR(*position.success_rate.sd, std::sqrt(2 * 0.25 * 0.25), 1e-12);
  EXPECT_FALSE(rows[0].delta.test_mse.sd);  // one seed: no spread
  const std::string csv = RenderSeedSummary(rows, Format::kCsv);
  EXPECT_NE(csv.find("4,position,2,13.23 +- 0.00,190.08 +- 1.41,189.08..191.08,0.25 +- 0.35,"
                     "0.00..0.50,1/4,0.00..0.75,0\n"),
            std::string::npos)
      << csv;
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

namespace bc::reports {
namespace {

// Captions are the station's own: what is shown, the units, the trial count,
// the bench and the success rule, all from the data, never the paper's words.
TEST(Captions, SayHowManyTrialsOnWhichBenchAndHowScored) {
  ReportData data = testing::ReportFixture();
  for (TrialInfo& t : data.trials) {
    t.bench = "bench:1";
    t.scorer = "auto";
    t.rule = SuccessRule{};
  }
  const std::string tex = RenderReport(data, Format::kLatex, Section::kTable1);
  EXPECT_EQ(tex.find("Mean squared error (MSE) of joint predictions"), std::string::npos);
  EXPECT_NE(tex.find("rad$^2$, $\\times 10^{-3}$"), std::string::npos);
  EXPECT_NE(tex.find("Each model ran 2 trials of 10 s at the demonstrated placements"),
            std::string::npos);
  EXPECT_NE(tex.find("on bench:1."), std::string::npos);
  // The rule the trials were scored by, as stored with them.
  EXPECT_NE(tex.find("centred within 5.0 px with at least 90\\% of it in view"), std::string::npos);
  EXPECT_NE(tex.find("0.020 rad in a tick over the 5 ticks before it (on the servo horns"),
            std::string::npos);
  data.trials.front().rule->settle_step_rad = 0.05;
  EXPECT_NE(RenderReport(data, Format::kLatex, Section::kTable1).find("(or, for some trials, "),
            std::string::npos);
  EXPECT_NE(tex.find("scored from the simulator's ground truth"), std::string::npos);
  for (Section s : {Section::kWilson, Section::kGeneralisation, Section::kPaper, Section::kSeeds,
                    Section::kBehaviour}) {
    EXPECT_NE(RenderReport(data, Format::kLatex, s).find("on bench:1."), std::string::npos)
        << static_cast<int>(s);
  }
  // Plain-text formats keep their one-line notes; the context is for captions.
  EXPECT_EQ(RenderReport(data, Format::kTable, Section::kTable1).find("Each model ran"),
            std::string::npos);
  EXPECT_EQ(TrialContext(ReportData{}), "");
}

}  // namespace
}  // namespace bc::reports
