// Contact sheets of the fixed bench bench:1 for people to look at (not a
// test): `bench_sheets DIR` writes, for the placements -1, +0.5 and +1, one
// expert episode (every 4th frame) and the centred view of four episodes,
// plus the centred views of four randomised-mode episodes for comparison.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "drivers/sim/frame_images.hpp"
#include "drivers/sim/sim_world.hpp"
#include "engine/clock.hpp"
#include "engine/trial_rules.hpp"
#include "tests/drivers/sim/centring.hpp"
#include "tests/drivers/sim/episode.hpp"

namespace {

using namespace bc;
using namespace bc::sim;

using testing::CentredFrame;

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "/tmp/bench-sheets";
  const std::vector<std::pair<double, std::string>> placements = {
      {-1.0, "left"}, {0.5, "mid+0.5"}, {1.0, "right"}};
  std::vector<Frame> centred, randomised;
  SimOptions fixed_opt, random_opt;
  fixed_opt.bench = Bench::FromSeed(kDefaultBenchSeed);
  random_opt.bench = Bench::Randomised();
  for (const auto& [offset, name] : placements) {
    const testing::Episode ep = testing::RunExpertEpisode(offset, 7, 200, fixed_opt);
    WriteContactSheet(ep.frames, 4, dir + "/episode-" + name + ".png");
    WriteFramePng(ep.frames.front(), dir + "/start-" + name + ".png", 6);
    WriteFramePng(ep.frames.back(), dir + "/end-" + name + ".png", 6);
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      centred.push_back(CentredFrame(fixed_opt, offset, seed));
      randomised.push_back(CentredFrame(random_opt, offset, seed));
    }
    std::printf("%s: %zu frames, stopped %d\n", name.c_str(), ep.frames.size(), ep.stopped);
  }
  // Rows of four: left, +0.5, right; columns: episode seeds 1..4.
  WriteContactSheet(centred, 1, dir + "/centred-bench1.png");
  WriteContactSheet(randomised, 1, dir + "/centred-randomised.png");
  const Pose cam = CameraPose(kStartPose);
  std::printf("%s camera at start %.0f %.0f %.0f\n%s\n", fixed_opt.bench.Id().c_str(),
              cam.position.x, cam.position.y, cam.position.z,
              nlohmann::json(fixed_opt.bench).dump().c_str());
  return 0;
}
