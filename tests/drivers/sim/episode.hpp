#pragma once
// A minimal expert episode loop for the simulator tests (the product's
// recording loop lives in engine/): grab, read a[t], poll, command
// SafetyClamp(a + v * dt), record a TrialStep with ground truth.
#include <vector>

#include "drivers/sim/expert_teleop.hpp"
#include "drivers/sim/sim_operator.hpp"
#include "drivers/sim/sim_world.hpp"
#include "engine/clock.hpp"
#include "engine/safety.hpp"

namespace bc::sim::testing {

struct Episode {
  std::vector<TrialStep> steps;
  std::vector<Frame> frames;
  bool stopped = false;  ///< the expert pressed Stop
};

/// a[t+1] = SafetyClamp(a[t] + v * dt): how every loop turns stick speeds into a command.
inline Joints CommandFor(const Joints& a, const TeleopCommand& cmd, const JointLimits& limits) {
  Joints target{};
  for (int j = 0; j < kJointCount; ++j) target[j] = a[j] + cmd.velocity[j] * kTickSeconds;
  return SafetyClamp(target, a, limits);
}

/// Reads the arm and commands it from `cmd` (for loops that do not record).
inline void DriveOneTick(SimWorld& world, const TeleopCommand& cmd) {
  Joints a{};
  world.arm().Read(a);
  world.arm().Write(CommandFor(a, cmd, world.arm().Limits()));
}

/// One episode driven by `op` (the human-like operator or the scripted expert).
inline Episode RunOperatorEpisode(SimOperator op, double offset, std::uint64_t seed,
                                  int max_ticks = 200, const SimOptions& options = {}) {
  VirtualClock clock;
  SimWorld world(offset, seed, clock, options);
  const std::unique_ptr<Teleop> teleop = MakeSimOperator(op, world, seed);
  Teleop& expert = *teleop;
  Episode ep;
  clock.Restart();
  for (int t = 0; t < max_ticks; ++t) {
    clock.WaitNextTick();
    Frame frame;
    world.camera().Grab(frame);
    Joints a{};
    world.arm().Read(a);
    TeleopCommand cmd;
    expert.Poll(cmd);
    TrialStep step;
    step.index = t;
    step.t_ms = clock.NowMs();
    step.joints = a;
    step.truth = world.Truth();
    ep.frames.push_back(frame);
    if (cmd.Has(kButtonStop)) {
      step.command = a;
      ep.steps.push_back(step);
      ep.stopped = true;
      break;
    }
    step.command = CommandFor(a, cmd, world.arm().Limits());
    world.arm().Write(step.command);
    ep.steps.push_back(step);
  }
  return ep;
}

inline Episode RunExpertEpisode(double offset, std::uint64_t seed, int max_ticks = 200,
                                const SimOptions& options = {}) {
  return RunOperatorEpisode(SimOperator::kHumanLike, offset, seed, max_ticks, options);
}

}  // namespace bc::sim::testing
