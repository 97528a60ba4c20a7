// Round trips of every record type through the store.
#include "db/store.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/db/store_fixture.hpp"

namespace bc::db {
namespace {

void ExpectFramesEqual(const FrameRecord& a, const FrameRecord& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.t_ms, b.t_ms);
  EXPECT_EQ(a.frame, b.frame);
  EXPECT_EQ(a.joints, b.joints);
  EXPECT_EQ(a.command, b.command);
}

ModelRecord SampleModel(std::int64_t demo_a, std::int64_t demo_b,
                        std::optional<std::int64_t> experiment) {
  ModelRecord m;
  m.arch = "cnn4-lstm";
  m.rep = ActionRep::kPosition;
  m.hyper.history = 12;
  m.hyper.conv1 = 8;
  m.hyper.hidden = 64;
  m.hyper.lr = 3.0e-4;
  m.hyper.batch = 16;
  m.hyper.epochs = 7;
  m.hyper.seed = 0xffffffffffffffffull;
  m.train_demo_ids = {demo_b, demo_a};  // order kept as given
  m.val_demo_ids = {demo_a};
  m.test_demo_ids = {demo_b};
  m.split_seed = 99;
  m.norm.mean = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  m.norm.std = {1.0 / 3.0, 2, 3, 4, 5, 6e-9};
  m.weights = {1.5f, -2.25f, 0.0f, 1e-30f, 3.14159f, -0.0f};
  m.curve = {{1, 0.9, 0.01, 1.25}, {2, 0.5, std::numeric_limits<double>::infinity(), 2.5}};
  m.best_epoch = 2;
  m.train_mse = {0.001, {1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3}};
  m.val_mse = {0.002, {1, 2, 3, 4, 5, 6}};
  m.test_mse = {0.003, {0.1, 0.2, 0.3, 0.4, 0.5, -0.6}};
  m.wall_seconds = 42.5;
  m.code_version = "v0.1.0-3-gabc123";
  m.created_ms = 1714560000999;
  m.experiment_id = experiment;
  m.notes = "sweep member";
  return m;
}

void ExpectModelsEqual(const ModelRecord& a, const ModelRecord& b, bool with_weights) {
  EXPECT_EQ(a.arch, b.arch);
  EXPECT_EQ(a.rep, b.rep);
  EXPECT_EQ(a.hyper, b.hyper);
  EXPECT_EQ(a.train_demo_ids, b.train_demo_ids);
  EXPECT_EQ(a.val_demo_ids, b.val_demo_ids);
  EXPECT_EQ(a.test_demo_ids, b.test_demo_ids);
  EXPECT_EQ(a.split_seed, b.split_seed);
  EXPECT_EQ(a.norm, b.norm);
  if (with_weights) {
    ASSERT_EQ(a.weights.size(), b.weights.size());
    for (std::size_t i = 0; i < a.weights.size(); ++i) {
      EXPECT_EQ(std::signbit(a.weights[i]), std::signbit(b.weights[i]));
      EXPECT_EQ(a.weights[i], b.weights[i]);
    }
  }
  EXPECT_EQ(a.curve, b.curve);
  EXPECT_EQ(a.best_epoch, b.best_epoch);
  EXPECT_EQ(a.train_mse, b.train_mse);
  EXPECT_EQ(a.val_mse, b.val_mse);
  EXPECT_EQ(a.test_mse, b.test_mse);
  EXPECT_EQ(a.wall_seconds, b.wall_seconds);
  EXPECT_EQ(a.code_version, b.code_version);
  EXPECT_EQ(a.created_ms, b.created_ms);
  EXPECT_EQ(a.experiment_id, b.experiment_id);
  EXPECT_EQ(a.notes, b.notes);
}

TEST_F(StoreTest, DemoAndFramesRoundTrip) {
  Store store(PathIn("s.db"));
  const DemoInfo info = SampleDemo();
  auto writer = store.BeginDemo(info);
  std::vector<FrameRecord> frames;
  for (int i = 0; i < 5; ++i) {
    frames.push_back(SampleFrame(i));
    ASSERT_TRUE(writer->Append(frames.back()).ok());
  }
  DemoInfo done = info;
  done.status = DemoStatus::kComplete;
  done.ended_ms = info.started_ms + 500;
  done.achieved_hz = 9.875;
  done.late_ticks = 2;
  done.notes = "kept";
  ASSERT_TRUE(writer->Finish(done).ok());

  const DemoInfo got = store.GetDemo(writer->id());
  EXPECT_EQ(got.id, writer->id());
  EXPECT_EQ(got.placement, "right");
  EXPECT_EQ(got.offset, 1.0);
  EXPECT_EQ(got.start_pose, info.start_pose);
  EXPECT_EQ(got.operator_name, "ada");
  EXPECT_EQ(got.driver, "sim");
  EXPECT_EQ(got.started_ms, info.started_ms);
  EXPECT_EQ(got.ended_ms, done.ended_ms);
  EXPECT_EQ(got.status, DemoStatus::kComplete);
  EXPECT_EQ(got.frame_count, 5);
  EXPECT_EQ(got.achieved_hz, 9.875);
  EXPECT_EQ(got.late_ticks, 2);
  EXPECT_EQ(got.seed, info.seed);
  EXPECT_EQ(got.config, info.config);
  EXPECT_EQ(got.notes, "kept");
  EXPECT_EQ(got.writer_pid, getpid());

  const auto loaded = store.LoadFrames(writer->id());
  ASSERT_EQ(loaded.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) ExpectFramesEqual(loaded[i], frames[i]);
  ASSERT_EQ(store.ListDemos().size(), 1u);
}

TEST_F(StoreTest, DemoFaultFinishKeepsFaultAndFrames) {
  Store store(PathIn("s.db"));
  auto writer = store.BeginDemo(SampleDemo());
  ASSERT_TRUE(writer->Append(SampleFrame(0)).ok());
  DemoInfo done = SampleDemo();
  done.status = DemoStatus::kCutShort;
  done.fault = "ssc32: no reply to QP";
  ASSERT_TRUE(writer->Finish(done).ok());
  const DemoInfo got = store.GetDemo(writer->id());
  EXPECT_EQ(got.status, DemoStatus::kCutShort);
  EXPECT_EQ(got.fault, "ssc32: no reply to QP");
  EXPECT_EQ(got.frame_count, 1);
  const CheckReport report = store.Check();
  ASSERT_EQ(report.cut_short_demos.size(), 1u);
  EXPECT_TRUE(report.healthy);
}

TEST_F(StoreTest, WriterRejectsDuplicateFrameAndSecondFinishAsStatus) {
  Store store(PathIn("s.db"));
  auto writer = store.BeginDemo(SampleDemo());
  ASSERT_TRUE(writer->Append(SampleFrame(0)).ok());
  EXPECT_FALSE(writer->Append(SampleFrame(0)).ok());
  DemoInfo still_recording = SampleDemo();
  EXPECT_FALSE(writer->Finish(still_recording).ok());
  still_recording.status = DemoStatus::kDiscarded;
  EXPECT_TRUE(writer->Finish(still_recording).ok());
  EXPECT_FALSE(writer->Finish(still_recording).ok());
  EXPECT_FALSE(writer->Append(SampleFrame(1)).ok());
  EXPECT_EQ(store.GetDemo(writer->id()).status, DemoStatus::kDiscarded);
  EXPECT_EQ(store.LoadFrames(writer->id()).size(), 1u);
}

TEST_F(StoreTest, WriterDroppedWithoutFinishMarksDemoCutShort) {
  Store store(PathIn("s.db"));
  std::int64_t id = 0;
  {
    auto writer = store.BeginDemo(SampleDemo());
    id = writer->id();
    ASSERT_TRUE(writer->Append(SampleFrame(0)).ok());
  }
  const DemoInfo got = store.GetDemo(id);
  EXPECT_EQ(got.status, DemoStatus::kCutShort);
  EXPECT_EQ(got.fault, "recording ended without Finish");
  EXPECT_EQ(got.frame_count, 1);
}

TEST_F(StoreTest, SetDemoStatusAndMissingDemoErrors) {
  Store store(PathIn("s.db"));
  auto writer = store.BeginDemo(SampleDemo());
  ASSERT_TRUE(writer
                  ->Finish([] {
                    DemoInfo d = SampleDemo();
                    d.status = DemoStatus::kComplete;
                    return d;
                  }())
                  .ok());
  store.SetDemoStatus(writer->id(), DemoStatus::kDiscarded);
  EXPECT_EQ(store.GetDemo(writer->id()).status, DemoStatus::kDiscarded);
  try {
    store.GetDemo(12);
    FAIL() << "no throw";
  } catch (const StoreError& e) {
    EXPECT_EQ(std::string(e.what()), store.path() + ": no demo 12");
  }
  EXPECT_THROW(store.SetDemoStatus(12, DemoStatus::kComplete), StoreError);
}

TEST_F(StoreTest, ModelRoundTripsEveryField) {
  Store store(PathIn("s.db"));
  const std::int64_t a = store.BeginDemo(SampleDemo())->id();
  const std::int64_t b = store.BeginDemo(SampleDemo())->id();
  const std::int64_t exp = store.CreateExperiment({0, "sweep", "{}", "running", 1, 0, ""});
  const ModelRecord m = SampleModel(a, b, exp);
  const std::int64_t id = store.InsertModel(m);
  const ModelRecord got = store.GetModel(id);
  EXPECT_EQ(got.id, id);
  ExpectModelsEqual(got, m, true);

  const auto listed = store.ListModels();
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_TRUE(listed[0].weights.empty());
  ExpectModelsEqual(listed[0], m, false);
}

TEST_F(StoreTest, ModelNonFiniteMetricsRoundTrip) {
  Store store(PathIn("s.db"));
  ModelRecord m;
  m.val_mse.overall = std::numeric_limits<double>::quiet_NaN();
  m.val_mse.per_joint[3] = std::numeric_limits<double>::quiet_NaN();
  m.hyper.lr = std::numeric_limits<double>::infinity();
  m.curve = {
      {1, std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::infinity(), 0}};
  const ModelRecord got = store.GetModel(store.InsertModel(m));
  EXPECT_TRUE(std::isnan(got.val_mse.overall));
  EXPECT_TRUE(std::isnan(got.val_mse.per_joint[3]));
  EXPECT_TRUE(std::isinf(got.hyper.lr));
  ASSERT_EQ(got.curve.size(), 1u);
  EXPECT_TRUE(std::isnan(got.curve[0].train_loss));
  EXPECT_EQ(got.curve[0].val_mse, -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(got.weights.empty());
}

TEST_F(StoreTest, ModelWithUnknownDemoIsRefused) {
  Store store(PathIn("s.db"));
  ModelRecord m;
  m.train_demo_ids = {777};
  EXPECT_THROW(store.InsertModel(m), StoreError);
  EXPECT_TRUE(store.ListModels().empty());  // the transaction left nothing behind
}

TEST_F(StoreTest, CorruptWeightBlobIsStoreError) {
  const std::string path = PathIn("s.db");
  std::int64_t id = 0;
  {
    Store store(path);
    ModelRecord m;
    m.weights = {1.0f, 2.0f, 3.0f, 4.0f};
    id = store.InsertModel(m);
  }
  {
    Connection raw(path, false);
    std::vector<std::uint8_t> flipped(16, 0);
    flipped[5] = 0x80;
    Statement st(raw, "UPDATE models SET weights = ? WHERE id = ?");
    st.AddAll(std::span<const std::uint8_t>(flipped), id).Run();
  }
  Store store(path);
  try {
    store.GetModel(id);
    FAIL() << "no throw";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(store.Check().healthy);
  {
    Connection raw(path, false);
    const std::vector<std::uint8_t> short_blob(10, 0);
    Statement st(raw, "UPDATE models SET weights = ? WHERE id = ?");
    st.AddAll(std::span<const std::uint8_t>(short_blob), id).Run();
  }
  try {
    store.GetModel(id);
    FAIL() << "no throw";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("10 bytes"), std::string::npos) << e.what();
  }
}

TEST_F(StoreTest, TrialWithStepsTruthFramesAndClosuresRoundTrips) {
  Store store(PathIn("s.db"));
  const std::int64_t exp = store.CreateExperiment({0, "sweep", "{}", "running", 1, 0, ""});
  const std::int64_t model = store.InsertModel(ModelRecord{});
  TrialInfo info;
  info.model_id = model;
  info.experiment_id = exp;
  info.placement = "+0.50";
  info.offset = 0.5;
  info.driver = "sim";
  info.started_ms = 1714560001000;
  info.scorer = "auto";
  info.seed = 0x8000000000000001ull;
  info.notes = "n";
  auto writer = store.BeginTrial(info);
  std::vector<TrialStep> steps(3);
  for (int i = 0; i < 3; ++i) {
    steps[i].index = i;
    steps[i].t_ms = 100 * i;
    for (int j = 0; j < kJointCount; ++j) {
      steps[i].joints[j] = 0.01 * i + j;
      steps[i].command[j] = -0.02 * i - j;
    }
  }
  steps[0].truth = GroundTruth{31.5, 30.25, 0.4, Joints{0.5, -0.25, 1.0, 0.0, 0.125, 1.5}};
  steps[1].truth = GroundTruth{32.0, 29.0, 0.0, std::nullopt};
  steps[1].frame = SampleFrame(9).frame;
  for (const TrialStep& s : steps) ASSERT_TRUE(writer->AppendStep(s).ok());
  TrialInfo done = info;
  done.ended_ms = info.started_ms + 10000;
  done.outcome = TrialOutcome::kFailure;
  done.reason = FailureReason::kRepeatedClosure;
  done.closures = {{1, 100}, {2, 200}};
  done.fault = "";
  done.behaviour = BehaviourMetrics{std::nullopt, 0.125, 0.0625, 3, -0.375};
  done.rule = SuccessRule{4.5, 0.8, 6, 0.03, SettleOn::kHorns};
  done.judgement = ClosureJudgement{-0.5, 3.25, 0.75, std::nullopt, std::nullopt, SettleOn::kHorns};
  ASSERT_TRUE(writer->Finish(done).ok());

  const TrialInfo got = store.GetTrial(writer->id());
  EXPECT_EQ(got.model_id, model);
  EXPECT_EQ(got.experiment_id, exp);
  EXPECT_EQ(got.placement, "+0.50");
  EXPECT_EQ(got.offset, 0.5);
  EXPECT_EQ(got.driver, "sim");
  EXPECT_EQ(got.started_ms, info.started_ms);
  EXPECT_EQ(got.ended_ms, done.ended_ms);
  EXPECT_EQ(got.step_count, 3);
  EXPECT_EQ(got.closures, done.closures);
  EXPECT_EQ(got.outcome, TrialOutcome::kFailure);
  EXPECT_EQ(got.reason, FailureReason::kRepeatedClosure);
  EXPECT_EQ(got.scorer, "auto");
  EXPECT_EQ(got.seed, info.seed);
  EXPECT_EQ(got.notes, "n");
  EXPECT_EQ(got.writer_pid, getpid());
  EXPECT_EQ(got.behaviour, done.behaviour);
  EXPECT_EQ(got.rule, done.rule);
  EXPECT_EQ(got.judgement, done.judgement);

  const auto loaded = store.LoadTrialSteps(writer->id());
  ASSERT_EQ(loaded.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(loaded[i].index, steps[i].index);
    EXPECT_EQ(loaded[i].t_ms, steps[i].t_ms);
    EXPECT_EQ(loaded[i].joints, steps[i].joints);
    EXPECT_EQ(loaded[i].command, steps[i].command);
    EXPECT_EQ(loaded[i].truth, steps[i].truth);
    EXPECT_EQ(loaded[i].frame, steps[i].frame);
  }
  EXPECT_EQ(store.ListTrials().size(), 1u);
  EXPECT_EQ(store.ListTrials(exp).size(), 1u);
  EXPECT_TRUE(store.ListTrials(exp + 1).empty());
}

TEST_F(StoreTest, BehaviourWithTimeToCentreRoundTripsAndAbsentStaysAbsent) {
  Store store(PathIn("b.db"));
  TrialInfo info;
  info.model_id = store.InsertModel(ModelRecord{});
  for (const auto& behaviour :
       {std::optional<BehaviourMetrics>(BehaviourMetrics{2.5, 0.5, 0.25, 0, 0.25}),
        std::optional<BehaviourMetrics>()}) {
    auto writer = store.BeginTrial(info);
    TrialInfo done = info;
    done.outcome = TrialOutcome::kSuccess;
    done.behaviour = behaviour;
    ASSERT_TRUE(writer->Finish(done).ok());
    EXPECT_EQ(store.GetTrial(writer->id()).behaviour, behaviour);
  }
}

TEST_F(StoreTest, TrialOfUnknownModelIsRefused) {
  Store store(PathIn("s.db"));
  TrialInfo info;
  info.model_id = 5;
  EXPECT_THROW(store.BeginTrial(info), StoreError);
  EXPECT_TRUE(store.ListTrials().empty());
}

TEST_F(StoreTest, ExperimentRoundTripsAndUpdates) {
  Store store(PathIn("s.db"));
  ExperimentRecord e{0, "table1", R"({"counts":[2,4,8]})", "running", 1714560000000, 0, "x"};
  e.id = store.CreateExperiment(e);
  ExperimentRecord got = store.GetExperiment(e.id);
  EXPECT_EQ(got.name, e.name);
  EXPECT_EQ(got.config_json, e.config_json);
  EXPECT_EQ(got.status, "running");
  EXPECT_EQ(got.created_ms, e.created_ms);
  e.status = "complete";
  e.finished_ms = 1714569999000;
  e.notes = "done";
  store.UpdateExperiment(e);
  got = store.GetExperiment(e.id);
  EXPECT_EQ(got.status, "complete");
  EXPECT_EQ(got.finished_ms, e.finished_ms);
  EXPECT_EQ(got.notes, "done");
  EXPECT_EQ(store.ListExperiments().size(), 1u);
  e.id = 99;
  EXPECT_THROW(store.UpdateExperiment(e), StoreError);
  EXPECT_THROW(store.GetExperiment(99), StoreError);
}

TEST_F(StoreTest, BoundParametersSurviveHostileText) {
  std::string binaryish;
  for (int c = 1; c < 256; ++c) binaryish.push_back(static_cast<char>(c));
  const std::vector<std::string> hostile = {"it's \"quoted\" `here`", "'); DROP TABLE demos;--",
                                            binaryish, std::string(1 << 20, 'n') + "'end"};
  Store store(PathIn("s.db"));
  for (const std::string& text : hostile) {
    DemoInfo d = SampleDemo();
    d.operator_name = text;
    d.notes = text;
    d.placement = text;
    const std::int64_t id = store.BeginDemo(d)->id();
    const DemoInfo got = store.GetDemo(id);
    EXPECT_EQ(got.operator_name, text);
    EXPECT_EQ(got.notes, text);
    EXPECT_EQ(got.placement, text);

    ModelRecord m;
    m.notes = text;
    m.code_version = text;
    EXPECT_EQ(store.GetModel(store.InsertModel(m)).notes, text);
    const std::int64_t e = store.CreateExperiment({0, text, text, "running", 0, 0, text});
    EXPECT_EQ(store.GetExperiment(e).name, text);
  }
  EXPECT_EQ(store.ListDemos().size(), hostile.size());
  EXPECT_TRUE(store.Check().healthy);
}

TEST_F(StoreTest, CheckCountsRecordsByStatusPlacementAndOutcome) {
  Store store(PathIn("s.db"));
  for (int i = 0; i < 3; ++i) {
    DemoInfo d = SampleDemo();
    d.placement = i == 0 ? "left" : "right";
    auto w = store.BeginDemo(d);
    ASSERT_TRUE(w->Append(SampleFrame(0)).ok());
    d.status = i == 2 ? DemoStatus::kDiscarded : DemoStatus::kComplete;
    ASSERT_TRUE(w->Finish(d).ok());
  }
  TrialInfo t;
  t.model_id = store.InsertModel(ModelRecord{});
  auto tw = store.BeginTrial(t);
  for (int i = 0; i < 2; ++i) {  // one closure, judged settled by the operator
    TrialStep s;
    s.index = i;
    s.t_ms = 100 * i;
    s.joints[kGripper] = i == 0 ? 0.0 : 1.0;
    ASSERT_TRUE(tw->AppendStep(s).ok());
  }
  t.outcome = TrialOutcome::kSuccess;
  t.scorer = "operator";
  t.closures = {{1, 100}};
  ASSERT_TRUE(tw->Finish(t).ok());
  const CheckReport r = store.Check();
  EXPECT_TRUE(r.healthy);
  EXPECT_EQ(r.integrity, "ok");
  EXPECT_EQ(r.foreign_key_violations, 0);
  EXPECT_EQ(r.demos, 3);
  EXPECT_EQ(r.frames, 3);
  EXPECT_EQ(r.models, 1);
  EXPECT_EQ(r.trials, 1);
  EXPECT_EQ(r.demos_by_status.at("complete"), 2);
  EXPECT_EQ(r.demos_by_status.at("discarded"), 1);
  EXPECT_EQ(r.demos_by_placement.at("left"), 1);
  EXPECT_EQ(r.demos_by_placement.at("right"), 2);
  EXPECT_EQ(r.trials_by_outcome.at("success"), 1);
  EXPECT_TRUE(r.interrupted_demos.empty());
  EXPECT_TRUE(r.cut_short_demos.empty());
}

TEST_F(StoreTest, CheckListsLateDemosAndTrialsButStaysHealthy) {
  Store store(PathIn("s.db"));
  std::int64_t late_demo = 0;
  for (int i = 0; i < 2; ++i) {
    DemoInfo d = SampleDemo();
    d.clock = "wall";
    auto w = store.BeginDemo(d);
    ASSERT_TRUE(w->Append(SampleFrame(0)).ok());
    d.status = DemoStatus::kComplete;
    d.late_ticks = i == 0 ? 3 : 0;
    d.worst_period_ms = i == 0 ? 180.4 : 101.0;
    ASSERT_TRUE(w->Finish(d).ok());
    if (i == 0) late_demo = w->id();
  }
  TrialInfo t;
  t.model_id = store.InsertModel(ModelRecord{});
  t.clock = "wall";
  auto tw = store.BeginTrial(t);
  t.outcome = TrialOutcome::kFailure;
  t.reason = FailureReason::kNoClosure;
  t.scorer = "operator";
  t.late_ticks = 2;
  t.worst_period_ms = 250.0;
  ASSERT_TRUE(tw->Finish(t).ok());
  const CheckReport r = store.Check();
  EXPECT_TRUE(r.healthy);
  ASSERT_EQ(r.late_demos.size(), 1u);
  EXPECT_EQ(r.late_demos[0].id, late_demo);
  EXPECT_EQ(r.late_demos[0].late_ticks, 3);
  EXPECT_EQ(r.late_demos[0].worst_period_ms, 180.4);
  ASSERT_EQ(r.late_trials.size(), 1u);
  EXPECT_EQ(r.late_trials[0].id, tw->id());
  EXPECT_EQ(r.late_trials[0].clock, "wall");
  EXPECT_EQ(r.late_trials[0].late_ticks, 2);
  EXPECT_EQ(r.late_trials[0].worst_period_ms, 250.0);
}

TEST_F(StoreTest, BatchedWriterCommitsInGroupsAndOnFinish) {
  Store store(PathIn("s.db"));
  auto writer = store.BeginDemo(SampleDemo(), FlushPolicy::kBatched);
  const int total = kGroupCommitFrames + 10;
  for (int i = 0; i < total; ++i) ASSERT_TRUE(writer->Append(SampleFrame(i)).ok());
  // A second connection sees only committed groups.
  Store reader(store.path());
  EXPECT_EQ(reader.GetDemo(writer->id()).frame_count, kGroupCommitFrames);
  // Other writes through the same Store join the open group as a savepoint.
  const std::int64_t model = store.InsertModel(ModelRecord{});
  EXPECT_FALSE(writer->Append(SampleFrame(0)).ok());  // duplicate: only this row undone
  DemoInfo done = SampleDemo();
  done.status = DemoStatus::kComplete;
  ASSERT_TRUE(writer->Finish(done).ok());
  EXPECT_EQ(reader.GetDemo(writer->id()).frame_count, total);
  EXPECT_EQ(reader.GetDemo(writer->id()).status, DemoStatus::kComplete);
  EXPECT_EQ(reader.GetModel(model).id, model);
}

TEST_F(StoreTest, BatchedWriterDroppedWithoutFinishKeepsPendingFrames) {
  Store store(PathIn("s.db"));
  std::int64_t id = 0;
  {
    auto writer = store.BeginDemo(SampleDemo(), FlushPolicy::kBatched);
    id = writer->id();
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(writer->Append(SampleFrame(i)).ok());
  }
  Store reader(store.path());
  EXPECT_EQ(reader.GetDemo(id).frame_count, 3);
  EXPECT_EQ(reader.GetDemo(id).status, DemoStatus::kCutShort);
}

TEST_F(StoreTest, MovedStoreKeepsWorking) {
  Store first(PathIn("s.db"));
  auto writer = first.BeginDemo(SampleDemo());
  Store second = std::move(first);
  ASSERT_TRUE(writer->Append(SampleFrame(0)).ok());
  EXPECT_EQ(second.LoadFrames(writer->id()).size(), 1u);
  writer.reset();  // a writer must not outlive the store that now owns the connection
  EXPECT_EQ(second.ListDemos().at(0).status, DemoStatus::kCutShort);
}

}  // namespace
}  // namespace bc::db
