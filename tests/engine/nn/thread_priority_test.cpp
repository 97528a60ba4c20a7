#include "engine/nn/thread_priority.hpp"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <thread>
#include <vector>

#include "engine/nn/worker_pool.hpp"

namespace bc::nn {
namespace {

struct Scheduling {
  int policy = -1;
  int nice = -100;
  bool operator==(const Scheduling&) const = default;
};

Scheduling ThisThread() {
  return {::sched_getscheduler(0),
          ::getpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)))};
}

// Each test lowers a thread of its own: lowering cannot be undone, and the
// test runner's thread must keep its scheduling.

TEST(TrainerThreads, LoweredThreadRunsBatchAtNice19) {
  Scheduling seen;
  std::string note;
  std::thread([&] {
    note = LowerThisThreadForTraining();
    seen = ThisThread();
  }).join();
  EXPECT_EQ(seen.policy, SCHED_BATCH);
  EXPECT_EQ(seen.nice, 19);
  EXPECT_EQ(note, "SCHED_BATCH nice 19");
}

TEST(TrainerThreads, BackgroundPoolWorkersRunBehindTheCaller) {
  std::thread([] {
    const Scheduling caller = ThisThread();
    std::vector<Scheduling> seen(2);
    {
      WorkerPool pool(2, /*background=*/true);
      auto task = [&](int, int worker) { seen[worker] = ThisThread(); };
      pool.Run(2, task);
    }
    EXPECT_EQ(seen[0], caller);  // worker 0 is the calling thread: the caller's to lower
    EXPECT_EQ(seen[1].policy, SCHED_BATCH);
    EXPECT_EQ(seen[1].nice, 19);
  }).join();
}

TEST(TrainerThreads, NormalPoolWorkersKeepTheCallersScheduling) {
  std::thread([] {
    const Scheduling caller = ThisThread();
    std::vector<Scheduling> seen(2);
    WorkerPool pool(2);
    auto task = [&](int, int worker) { seen[worker] = ThisThread(); };
    pool.Run(2, task);
    EXPECT_EQ(seen[1], caller);
  }).join();
}

TEST(TrainerThreads, SchedulingIsNamed) {
  std::string note;
  std::thread([&] { note = ThisThreadScheduling(); }).join();
  EXPECT_EQ(note.rfind("SCHED_", 0), 0u) << note;
  EXPECT_NE(note.find(" nice "), std::string::npos) << note;
}

}  // namespace
}  // namespace bc::nn
