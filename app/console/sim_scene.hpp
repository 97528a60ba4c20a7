#pragma once
// The rig worker's simulated clock and episode (rig_worker.cpp, rig_jobs.cpp).
#include <atomic>
#include <cstdint>
#include <memory>

#include "app/console/rig_worker.hpp"
#include "drivers/sim/sim_world.hpp"
#include "engine/arm_component.hpp"
#include "engine/clock.hpp"

namespace bc::app::console {

/// VirtualClock's time, readable from any thread: the UI thread's stop reads
/// the sim arm's pose (SimArm asks its clock) while the worker advances it.
class SharedVirtualClock final : public Clock {
 public:
  std::int64_t NowMs() const override { return now_ms_.load(); }
  bool WaitNextTick() override {
    if (first_) {
      first_ = false;
      return true;
    }
    now_ms_ += kTickMs;
    return true;
  }
  void Restart() override {
    now_ms_ = 0;
    first_ = true;
  }
  bool IsVirtual() const override { return true; }

 private:
  std::atomic<std::int64_t> now_ms_{0};
  bool first_ = true;  // worker thread only
};

/// A simulated episode: on the wall clock the operator drives it in real
/// time; on a virtual one the expert and the trials run as fast as the CPU
/// allows. The clock is declared first: the world keeps a reference to it,
/// and the arm component borrows the world's arm.
struct RigWorker::SimScene {
  SimScene(double offset, std::uint64_t seed, std::unique_ptr<Clock> c, const sim::Bench& bench)
      : clock(std::move(c)), world(offset, seed, *clock, OnBench(bench)), arm(world.arm()) {
    arm.Configure();
  }
  static sim::SimOptions OnBench(const sim::Bench& bench) {
    sim::SimOptions options;
    options.bench = bench;
    return options;
  }
  std::unique_ptr<Clock> clock;
  sim::SimWorld world;
  ArmComponent arm;
};

}  // namespace bc::app::console
