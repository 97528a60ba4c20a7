// The sweep cost model's meter: each service adds its phases, nested phases
// stay inside their parent, and with no meter nothing is counted.
#include "app/common/cost_meter.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "app/services/recording.hpp"
#include "app/services/training.hpp"
#include "app/services/trials.hpp"
#include "engine/nn/windows.hpp"
#include "tests/app/sweep/experiment_fixture.hpp"

namespace bc::app {
namespace {

class CostMeterTest : public testing::ExperimentFixture {
 protected:
  CostMeterTest() : ExperimentFixture("cost-meter-test") {}
};

TEST_F(CostMeterTest, ServicesAddTheirPhasesToTheActiveMeter) {
  CostMeter meter;
  SetActiveCostMeter(&meter);
  db::Store store(DbPath());
  const auto demos = CollectSimDemos(store, 3, PlacementPlan::Alternate(), 4, {});
  TrainRequest req;
  req.demos = 1;
  req.epochs = 1;
  req.min_steps = 3;
  const TrainedModel model = TrainAndStore(store, req);
  SimTrialRequest trial;
  trial.model_id = model.id;
  trial.seed = 1;
  RunSimTrialAndStore(store, model.record, trial);
  SetActiveCostMeter(nullptr);
  CollectSimDemos(store, 1, PlacementPlan::At(-1.0), 5, {});  // not counted

  EXPECT_EQ(meter.demos.load(), 3);
  EXPECT_EQ(meter.models.load(), 1);
  EXPECT_EQ(meter.trials.load(), 1);
  const std::vector<nn::DemoData> train = LoadDemoData(store, model.record.train_demo_ids);
  ASSERT_EQ(train.size(), 1u);
  const std::int64_t per_epoch = nn::WindowCount(train[0]);
  EXPECT_GT(per_epoch, 0);
  EXPECT_EQ(meter.windows.load() % per_epoch, 0);  // whole epochs over every window
  EXPECT_GE(meter.windows.load(), 3 * 32 / per_epoch * per_epoch);
  for (Cost c : {Cost::kPool, Cost::kPoolRender, Cost::kPoolStore, Cost::kTrainLoad, Cost::kTrain,
                 Cost::kModelStore, Cost::kTrial, Cost::kTrialRender, Cost::kTrialPolicy,
                 Cost::kTrialStore}) {
    EXPECT_GT(meter.Seconds(c), 0.0) << static_cast<int>(c);
  }
  EXPECT_LE(meter.Seconds(Cost::kPoolRender) + meter.Seconds(Cost::kPoolStore),
            meter.Seconds(Cost::kPool));
  EXPECT_LE(meter.Seconds(Cost::kTrialRender) + meter.Seconds(Cost::kTrialPolicy) +
                meter.Seconds(Cost::kTrialStore),
            meter.Seconds(Cost::kTrial));
}

}  // namespace
}  // namespace bc::app
