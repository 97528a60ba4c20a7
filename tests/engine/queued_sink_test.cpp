#include "engine/queued_sink.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "engine/recorder.hpp"
#include "tests/engine/fakes.hpp"

namespace bc {
namespace {

using testing::FakeArm;
using testing::FakeCamera;
using testing::MemoryDemoSink;
using testing::MemoryTrialSink;
using testing::ScriptedTeleop;

/// A sink whose writes wait until the test opens the gate, as a store
/// writer waits on another process's lock; records what it held at Finish.
class GatedDemoSink final : public DemoSink {
 public:
  Status Append(const FrameRecord& f) override {
    std::unique_lock lock(mutex_);
    open_.wait(lock, [this] { return opened_; });
    frames.push_back(f.index);
    return {};
  }
  Status Finish(const DemoInfo& info) override {
    std::lock_guard lock(mutex_);
    finished = info;
    frames_at_finish = static_cast<int>(frames.size());
    ++finishes;
    return {};
  }
  void Open() {
    {
      std::lock_guard lock(mutex_);
      opened_ = true;
    }
    open_.notify_all();
  }
  int Stored() {
    std::lock_guard lock(mutex_);
    return static_cast<int>(frames.size());
  }
  std::vector<int> frames;
  DemoInfo finished;
  int frames_at_finish = -1;
  int finishes = 0;

 private:
  std::mutex mutex_;
  std::condition_variable open_;
  bool opened_ = false;
};

FrameRecord Frame(int index) {
  FrameRecord f;
  f.index = index;
  f.t_ms = 100 * index;
  return f;
}

TEST(QueuedDemoSink, AppendReturnsWhileTheWriterIsHeldAndFinishWaitsForEveryFrame) {
  GatedDemoSink inner;
  QueuedDemoSink sink(inner);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(sink.Append(Frame(i)).ok());
  EXPECT_EQ(inner.Stored(), 0);  // nothing written yet: the loop did not wait
  std::thread release([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    inner.Open();
  });
  DemoInfo info;
  info.status = DemoStatus::kComplete;
  ASSERT_TRUE(sink.Finish(info).ok());
  release.join();
  EXPECT_EQ(inner.frames_at_finish, 10);  // the demo's end after all its frames
  EXPECT_EQ(inner.finishes, 1);
  EXPECT_EQ(inner.finished.status, DemoStatus::kComplete);
  EXPECT_EQ(inner.frames, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(sink.written(), 10);
  EXPECT_EQ(sink.deepest(), 10);
}

TEST(QueuedDemoSink, FullQueueIsAStoreFaultAndKeepsWhatWasHandedOver) {
  GatedDemoSink inner;
  QueuedDemoSink sink(inner, 4);
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(sink.Append(Frame(i)).ok());
  const Status full = sink.Append(Frame(4));
  EXPECT_EQ(full.code(), StatusCode::kStore);
  EXPECT_NE(full.what().find("the store fell behind"), std::string::npos) << full.what();
  inner.Open();
  DemoInfo info;
  info.status = DemoStatus::kCutShort;
  info.fault = full.what();
  ASSERT_TRUE(sink.Finish(info).ok());
  EXPECT_EQ(inner.frames, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(inner.finished.status, DemoStatus::kCutShort);
}

TEST(QueuedDemoSink, DestroyedWithoutFinishStillWritesEveryFrameHandedOver) {
  GatedDemoSink inner;
  {
    QueuedDemoSink sink(inner);
    for (int i = 0; i < 5; ++i) ASSERT_TRUE(sink.Append(Frame(i)).ok());
    inner.Open();
  }
  EXPECT_EQ(inner.Stored(), 5);
  EXPECT_EQ(inner.finishes, 0);  // the inner sink's own destructor ends the record
}

TEST(QueuedDemoSink, RefusedFrameStopsTheArmAndCutsTheDemoShort) {
  FakeArm arm;
  FakeCamera camera(arm);
  ScriptedTeleop teleop([](int) { return TeleopCommand{}; });  // never stops by itself
  WallClock clock(std::chrono::milliseconds(5));
  MemoryDemoSink inner;
  inner.fail_append_at = 2;  // "disk full" from the third frame on
  QueuedDemoSink sink(inner);
  RecordOptions options;
  options.realtime = false;
  options.max_ticks = 400;  // 2 s: the refusal reaches the loop long before
  const RecordResult r = RecordDemo(arm, camera, teleop, clock, {}, sink, options);
  EXPECT_FALSE(r.status.ok());
  EXPECT_NE(r.status.what().find("disk full"), std::string::npos) << r.status.what();
  EXPECT_EQ(r.info.status, DemoStatus::kCutShort);
  EXPECT_EQ(arm.estops, 1);  // the arm held its pose
  EXPECT_EQ(inner.frames.size(), 2u);
  EXPECT_EQ(inner.finishes, 1);
  EXPECT_EQ(inner.finished.status, DemoStatus::kCutShort);
  EXPECT_EQ(sink.written(), 2);
}

/// Fails every write: a store that refuses all.
class RefusingDemoSink final : public DemoSink {
 public:
  Status Append(const FrameRecord&) override { return Status::Fault(StatusCode::kStore, "full"); }
  Status Finish(const DemoInfo& info) override {
    finished = info;
    return {};
  }
  DemoInfo finished;
};

TEST(QueuedDemoSink, DemoIsNeverCompleteOverARefusedFrame) {
  RefusingDemoSink inner;
  QueuedDemoSink sink(inner);
  ASSERT_TRUE(sink.Append(Frame(0)).ok());  // refused later, on the writer thread
  DemoInfo info;
  info.status = DemoStatus::kComplete;  // the loop ended before it heard
  const Status st = sink.Finish(info);
  EXPECT_EQ(st.code(), StatusCode::kStore);
  EXPECT_EQ(inner.finished.status, DemoStatus::kCutShort);
  EXPECT_EQ(inner.finished.fault, "full");
}

TEST(QueuedTrialSink, FinishWritesEveryStepBeforeTheScore) {
  MemoryTrialSink inner;
  QueuedTrialSink sink(inner);
  for (int i = 0; i < 20; ++i) {
    TrialStep s;
    s.index = i;
    ASSERT_TRUE(sink.AppendStep(s).ok());
  }
  TrialInfo info;
  info.outcome = TrialOutcome::kSuccess;
  ASSERT_TRUE(sink.Finish(info).ok());
  ASSERT_EQ(inner.steps.size(), 20u);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(inner.steps[i].index, i);
  EXPECT_EQ(inner.finishes, 1);
  EXPECT_EQ(inner.finished.outcome, TrialOutcome::kSuccess);
}

}  // namespace
}  // namespace bc
