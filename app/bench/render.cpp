// `bcstation bench`: how fast the simulator renders wrist-camera frames.
#include <chrono>
#include <cmath>
#include <cstdint>

#include "app/bench/bench.hpp"
#include "drivers/sim/sim_world.hpp"
#include "engine/clock.hpp"

namespace bc::app {

nlohmann::json BenchRender(int frames) {
  frames = frames > 0 ? frames : 1;
  VirtualClock clock;
  sim::SimWorld world(-1.0, 1, clock);
  Joints q = world.StartPose();
  Frame frame;
  std::uint64_t checksum = 0;  // keeps the renders observable
  // Sweep the base so every frame has a different view (no caching effects).
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) {
    q[0] = 0.6 * std::sin(i * 0.01);
    world.arm().Write(q);
    clock.Advance(kTickMs);
    world.camera().Grab(frame);
    checksum += frame.rgb[(i * 97) % kFrameBytes];
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {{"render_frames", frames},
          {"render_seconds", seconds},
          {"render_frames_per_s", frames / seconds},
          {"render_supersample", world.options().render.supersample},
          {"render_checksum", checksum}};
}

}  // namespace bc::app
