#include "engine/nn/trainer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "engine/nn/batch_trainer.hpp"
#include "engine/nn/network.hpp"
#include "engine/nn/policy.hpp"
#include "engine/nn/synthetic.hpp"
#include "tests/engine/nn/gradient_check.hpp"

namespace bc::nn {
namespace {

// A reduced network and short demos keep these tests to about a second.
HyperParams Small() {
  HyperParams h = testing::SmallHyper();
  h.epochs = 2;
  h.lr = 3e-3;
  h.seed = 11;
  return h;
}

struct Data {
  std::vector<DemoData> demos;
  TrainSet set;
  Data() {
    for (int i = 0; i < 6; ++i) demos.push_back(MakeSyntheticDemo(i, i % 2 ? 0.8 : -0.8, 16, i));
    set.train = {&demos[0], &demos[1], &demos[2], &demos[3]};
    set.val = {&demos[4]};
    set.test = {&demos[5]};
  }
};

TEST(NnTrainer, DeterministicForASeedAndThreadCount) {
  const Data d;
  TrainOptions o;
  o.hyper = Small();
  o.min_steps = 12;
  o.threads = 1;
  const ModelRecord a = Train(d.set, o);
  o.threads = 2;
  const ModelRecord b = Train(d.set, o);
  EXPECT_EQ(a.weights, b.weights);  // bit-identical across thread counts
  EXPECT_EQ(a.test_mse, b.test_mse);
  o.threads = 3;  // more threads than chunks
  EXPECT_EQ(Train(d.set, o).weights, a.weights);
  // i.i.d. batches: more, smaller chunks per step.
  o.mode = BatchMode::kIid;
  o.threads = 1;
  const ModelRecord c = Train(d.set, o);
  o.threads = 2;
  EXPECT_EQ(Train(d.set, o).weights, c.weights);
  o.mode = BatchMode::kFrameSharing;
  o.hyper.seed = 12;
  EXPECT_NE(Train(d.set, o).weights, a.weights);
}

TEST(TrainerThreads, BackgroundTrainingGivesTheSameWeights) {
  // Scheduling moves when the workers run, never what they compute.
  const Data d;
  TrainOptions o;
  o.hyper = Small();
  o.min_steps = 12;
  o.threads = 2;
  const ModelRecord a = Train(d.set, o);
  o.background = true;
  const ModelRecord b = Train(d.set, o);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.test_mse, b.test_mse);
}

TEST(NnTrainer, SameWeightsWhateverTheHeapLayout) {
  // The full-size network, where buffers span many SIMD packets.
  const Data d;
  TrainOptions o;
  o.hyper.seed = 5;
  o.hyper.epochs = 1;
  o.min_steps = 6;
  const ModelRecord a = Train(d.set, o);
  // Shift where the allocator places the trainer's buffers.
  std::vector<std::vector<float>> junk;
  for (int n : {3, 7, 13, 29, 61, 125, 253, 509, 1021, 4093, 16381, 65521, 262139}) {
    junk.emplace_back(n, 1.f);
  }
  const ModelRecord b = Train(d.set, o);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.train_mse, b.train_mse);
}

TEST(NnTrainer, FillsTheRecordAndKeepsTheBestValCheckpoint) {
  const Data d;
  TrainOptions o;
  o.hyper = Small();
  o.min_steps = 40;
  o.rep = ActionRep::kPosition;
  int calls = 0;
  const ModelRecord m = Train(d.set, o, [&](const TrainProgress& p) {
    ++calls;
    EXPECT_GE(p.eta_seconds, 0.0);
    EXPECT_LE(p.batch, p.batches);
  });
  // 4 demos x 15 windows in runs of 4 (random phase): 8-10 steps an epoch, so
  // more than the 2 epochs asked for are needed to reach 40 steps.
  ASSERT_GE(m.curve.size(), 4u);
  EXPECT_GE(calls, 40);
  EXPECT_EQ(m.rep, ActionRep::kPosition);
  EXPECT_EQ(m.train_demo_ids, (std::vector<std::int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(m.test_demo_ids, (std::vector<std::int64_t>{5}));
  EXPECT_EQ(m.weights.size(), std::size_t(ParamLayout(NetShape::From(m.hyper)).total));
  double best = 1e300;
  for (const EpochPoint& p : m.curve) best = std::min(best, p.val_mse);
  EXPECT_DOUBLE_EQ(m.val_mse.overall, best);
  EXPECT_DOUBLE_EQ(m.curve[m.best_epoch - 1].val_mse, best);
  EXPECT_LT(m.curve.back().train_loss, m.curve.front().train_loss);
  EXPECT_GT(m.test_mse.overall, 0.0);
  EXPECT_NE(m.notes.find(std::to_string(m.curve.size()) + " epochs"), std::string::npos) << m.notes;
}

// The budget in epochs scales with the data through the steps an epoch has.
TEST(NnTrainLength, LeastAndMostEpochsScaleWithTheData) {
  HyperParams h;
  h.epochs = 100;
  h.patience = 10;
  EXPECT_EQ(TrainLength(h, 300, 4).least, 75);  // 2 demos: 300 steps need 75 epochs
  EXPECT_EQ(TrainLength(h, 300, 4).most, 100);
  EXPECT_EQ(TrainLength(h, 300, 114).least, 10);  // 64 demos: the patience
  EXPECT_EQ(TrainLength(h, 300, 1).least, 300);   // min_steps raises the least ...
  EXPECT_EQ(TrainLength(h, 300, 1).most, 300);    // ... and the most with it
  h.epochs = 5;
  EXPECT_EQ(TrainLength(h, 0, 114).least, 5);  // never past the most
  h.epochs = 100;
  h.patience = 0;  // a fixed length: exactly the most
  EXPECT_EQ(TrainLength(h, 300, 114).least, 100);
  EXPECT_EQ(TrainLength(h, 300, 114).most, 100);
}

// Training stops by the stated rule: at the most epochs, or once `patience`
// epochs have passed (after the least) without the best validation MSE
// improving by kMinImprovement; the kept checkpoint is the lowest val MSE.
TEST(NnTrainer, StopsOncePatienceRunsOutAndSaysWhy) {
  const Data d;
  for (const int patience : {2, 4}) {
    SCOPED_TRACE(patience);
    TrainOptions o;
    o.hyper = Small();
    o.hyper.epochs = 60;
    o.hyper.patience = patience;
    o.min_steps = 0;
    const ModelRecord m = Train(d.set, o);
    const int ran = static_cast<int>(m.curve.size());
    // Replay the rule on the stored curve.
    double best = std::numeric_limits<double>::infinity();
    int improved = 0;
    int stop = 0;
    for (const EpochPoint& p : m.curve) {
      if (p.val_mse < best * (1.0 - kMinImprovement)) {
        best = p.val_mse;
        improved = p.epoch;
      }
      if (p.epoch >= patience && p.epoch - improved >= patience) {
        stop = p.epoch;
        break;
      }
    }
    EXPECT_EQ(ran, stop == 0 ? 60 : stop);
    if (patience == 2) {
      EXPECT_LT(ran, 60);  // this data plateaus: the rule stopped it, not the budget
    }
    EXPECT_NE(m.notes.find(stop == 0 ? "its budget of 60 epochs" : "no 0.5% gain in"),
              std::string::npos)
        << m.notes;
    EXPECT_EQ(StillImproving(m), m.best_epoch == ran);
  }
}

TEST(NnTrainer, EmptySplitOrShortDemoOrCancelThrows) {
  Data d;
  TrainOptions o;
  o.hyper = Small();
  o.min_steps = 1;
  TrainSet s = d.set;
  s.val.clear();
  EXPECT_THROW(Train(s, o), std::invalid_argument);
  DemoData one = MakeSyntheticDemo(9, 0.5, 1, 1);
  s = d.set;
  s.train.push_back(&one);
  EXPECT_THROW(Train(s, o), std::invalid_argument);
  std::atomic<bool> cancel{true};
  EXPECT_THROW(Train(d.set, o, {}, &cancel), TrainingCancelled);
}

// The same windows give the same gradient whether their frames are shared
// in one chunk or encoded per window (float rounding aside).
TEST(NnBatchTrainer, FrameSharingGradientEqualsPerWindowGradient) {
  const Data d;
  const HyperParams h = Small();
  const NetShape shape = NetShape::From(h);
  const Normalisation norm = FitNormalisation(d.set.train, ActionRep::kDelta);
  const std::vector<float> params = InitParams(shape, 2);
  std::vector<WindowRef> refs;
  for (int t = 3; t < 9; ++t) refs.push_back({1, t});
  Chunk shared;
  BuildChunk(d.set.train, refs, h.history, shared);
  EXPECT_EQ(shared.frames.size(), 6u + 2u);
  std::vector<Chunk> single(refs.size());
  for (std::size_t i = 0; i < refs.size(); ++i)
    BuildChunk(d.set.train, std::span(&refs[i], 1), h.history, single[i]);
  BatchTrainer one(shape, h.history, ActionRep::kDelta, norm, d.set.train, {6, 8, 1}, 1);
  BatchTrainer many(shape, h.history, ActionRep::kDelta, norm, d.set.train, {1, 3, 6}, 2);
  std::vector<float> ga(params.size()), gb(params.size());
  const double la = one.Gradient(params, std::span(&shared, 1), ga);
  const double lb = many.Gradient(params, single, gb);
  EXPECT_NEAR(la, lb, 1e-6 * la);
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < ga.size(); ++i) {
    worst = std::max(worst, double(std::abs(ga[i] - gb[i])));
    scale = std::max(scale, double(std::abs(ga[i])));
  }
  EXPECT_LT(worst, 1e-4 * scale);
}

TEST(NnPolicy, StepsReproduceTrainingWindowsAndFaultOnNonFinite) {
  const Data d;
  TrainOptions o;
  o.hyper = Small();
  o.min_steps = 4;
  const ModelRecord m = Train(d.set, o);
  const DemoData& demo = d.demos[5];
  const std::vector<Joints> steps = PredictDemo(m, demo);
  ASSERT_EQ(steps.size(), demo.frames.size());
  // Against the network run on the training-style windows directly.
  const NetShape shape = NetShape::From(m.hyper);
  const int h = m.hyper.history, count = WindowCount(demo);
  Network<float> net(shape, Capacity{count + h, count + h, count, h, false});
  std::vector<WindowRef> refs;
  for (int t = 0; t < count; ++t) refs.push_back({0, t});
  const DemoData* demos[] = {&demo};
  Chunk c;
  BuildChunk(demos, refs, h, c);
  net.Encode(m.weights.data(), c.frames.data(), static_cast<int>(c.frames.size()));
  net.Forward(m.weights.data(), c.idx.data(), count, h);
  for (int t = 0; t < count; ++t) {
    const Joints p = ToJointPosition(net.Output() + t * 6, m.norm, m.rep, demo.joints[t]);
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(steps[t][j], p[j], 1e-5) << t;
  }
  ModelRecord bad = m;
  bad.weights.back() = std::nanf("");  // head bias of the gripper
  Policy policy(bad);
  policy.Reset(demo.frames[0]);
  Joints next = demo.joints[0];
  const Status s = policy.Step(demo.frames[0], demo.joints[0], next);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.what().find("gripper"), std::string::npos);
  EXPECT_EQ(next, demo.joints[0]);
}

}  // namespace
}  // namespace bc::nn
