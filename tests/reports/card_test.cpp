#include "reports/card.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "reports/format.hpp"
#include "tests/reports/fixture.hpp"
#include "tests/reports/golden.hpp"

namespace bc::reports {
namespace {

using testing::Golden;

CardData FixtureCard() {
  CardData c;
  c.experiment_id = 3;
  c.name = "sim sweep";
  c.status = "complete";
  c.created_utc = "2026-12-14 23:46 UTC";
  c.finished_utc = "2026-12-14 23:54 UTC";
  c.reproduce =
      "bcstation experiment --sim --counts 2,4 --reps delta,position --seeds 0 --trials 2 "
      "--offsets -0.5 --gen-trials 1 --pool 10 --pool-seed 0 --epochs 2 --min-steps 10 "
      "--bench bench:1";
  c.software = "v1-test";
  c.model_code_versions = {"v1-test"};
  c.benches = {"bench:1"};
  c.bench_json = R"({"id":"bench:1","mode":"fixed"})";
  c.calibration = "none: simulated arm";
  c.pool = 10;
  c.pool_counts = {{"left", "complete", 5}, {"right", "complete", 5}};
  c.other_counts = {{"left", "discarded", 1}, {"right", "cut_short", 2}};
  c.split_seed = 0;
  c.split_train = 8;
  c.split_val = 1;
  c.split_test = 1;
  c.min_steps = 10;
  c.models = {
      {1, ActionRep::kDelta, 2, 0, 2, 2, true, 0.0001, 0.0002, 0.0003, "00112233aabbccdd", "v1"},
      {2, ActionRep::kPosition, 4, 0, 1, 2, false, 0.001, 0.002, 0.003, "ffeeddccbbaa9988", "v1"}};
  c.trials = {10, 4, 4, 1, 1, 0, 6, 2};
  c.rules = {SuccessRule{}};
  c.trial_steps = 100;
  c.max_step = kAl5dLimits.max_step;
  c.results_markdown = RenderReport(testing::ReportFixture(), Format::kMarkdown, Section::kTable1);
  return c;
}

TEST(Card, MatchesGoldenFile) {
  const std::string card = RenderCard(FixtureCard());
  EXPECT_EQ(card, Golden("card.md", card));
}

TEST(Card, SaysEverythingAReaderNeedsWithoutTheStore) {
  const std::string card = RenderCard(FixtureCard());
  for (const char* want :
       {"## How to reproduce", "--bench bench:1", "## Bench and calibration", "`bench:1`",
        "| left | 0 | 1 |", "| right | 2 | 0 |", "8 train, 1 validation, 1 test",
        "`00112233aabbccdd`", "10 trials: 4 success, 4 failure", "1 aborted and 1 e-stopped",
        "## Results", "Demo Count",
        // The denominator is the epochs run, and a model still improving says so.
        "| 2/2 still improving |", "| 1/2 |", "1 model stopped at the budget",
        // The rule, the trial's length and the per-tick clamp.
        "## Success rule", "A trial is 100 ticks at 10 Hz (10.0 s)", "0.15 (base), 0.15 (shoulder)",
        "0.3 (gripper) rad of change a tick",
        "centred within 5.0 px with at least 90% of it in view",
        "0.020 rad in a tick over the 5 ticks before it (on the servo horns", "| patience |",
        "--figure mse|success|behaviour|curves"}) {
    EXPECT_NE(card.find(want), std::string::npos) << want;
  }
}

// A pool holding imported demos names each one, and the card no longer
// claims its command rebuilds the experiment in an empty store.
TEST(Card, APoolOfImportedDemosSaysWhereEachCameFrom) {
  CardData c = FixtureCard();
  c.pool_sources = {"9 recorded by this station (driver sim, bench bench:1)",
                    "demo 7: imported from lift.hdf5 data/demo_0"};
  c.pool_imported = true;
  const std::string card = RenderCard(c);
  EXPECT_NE(card.find("- demo 7: imported from lift.hdf5 data/demo_0\n"), std::string::npos)
      << card;
  EXPECT_NE(card.find("only in a store that holds the same imported demos"), std::string::npos);
  EXPECT_EQ(card.find("rebuilds the same experiment in an empty store"), std::string::npos);
}

TEST(Card, StoredTextCannotBreakTheMarkdown) {
  CardData c = FixtureCard();
  c.name = "a|b\n# not a heading";
  c.pool_counts = {{"le|ft", "complete", 1}};
  const std::string card = RenderCard(c);
  EXPECT_EQ(card.find("\n# not a heading"), std::string::npos);
  EXPECT_EQ(card.find("| le|ft |"), std::string::npos);
}

}  // namespace
}  // namespace bc::reports
