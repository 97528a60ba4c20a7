// `report --card` on a stored experiment: the page names what a reader needs
// to trust it without the store, and the command it prints reruns the sweep.
#include "app/sweep/card.hpp"

#include <gtest/gtest.h>

#include "tests/app/cli/cli_run.hpp"
#include "tests/app/sweep/experiment_fixture.hpp"

namespace bc::app {
namespace {

class CardCli : public testing::ExperimentFixture {
 protected:
  CardCli() : ExperimentFixture("card") {}
};

TEST_F(CardCli, CardOfAStoredExperimentReproducesAndChecksumsIt) {
  std::int64_t id = 0;
  {
    db::Store store(DbPath());
    id = RunExperiment(store, Tiny(), std::nullopt, {}).id;
  }
  const bc::testing::RunResult r = bc::testing::Bcstation(
      "report --db " + DbPath() + " --experiment " + std::to_string(id) + " --card");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("bcstation experiment --sim --counts 2,4 --reps delta,position"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("--bench bench:1"), std::string::npos);
  // Every setting of the stopping rule is in the command, so it trains alike.
  EXPECT_NE(r.out.find("--epochs 1 --patience 3 --min-steps 5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"id\": \"bench:1\""), std::string::npos);  // the bench, pretty
  db::Store store = db::Store::OpenReadOnly(DbPath());
  const reports::CardData card = LoadCardData(store, id);
  ASSERT_EQ(card.models.size(), 4u);
  for (const reports::CardModel& m : card.models) {
    EXPECT_EQ(m.weights_xxh64.size(), 16u);
    EXPECT_NE(r.out.find("`" + m.weights_xxh64 + "`"), std::string::npos);
  }
  EXPECT_EQ(card.trials.total, card.trials.success + card.trials.failure + card.trials.aborted +
                                   card.trials.estopped + card.trials.running);
  EXPECT_GT(card.trials.demonstrated, 0);
  EXPECT_NE(r.out.find("## Results"), std::string::npos);
}

TEST_F(CardCli, CardNeedsOneExperimentAndNothingElse) {
  { db::Store store(DbPath()); }
  for (const std::string& args :
       {std::string("--card"), std::string("--experiment 1 --card --table paper"),
        std::string("--experiment 1 --card --figure mse"), std::string("--experiment 7 --card")}) {
    const bc::testing::RunResult r = bc::testing::Bcstation("report --db " + DbPath() + " " + args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_EQ(bc::testing::Lines(r.out), 1) << args << ": " << r.out;
  }
}

}  // namespace
}  // namespace bc::app
