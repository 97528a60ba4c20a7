// Dataset export benchmark: `dataset export` of `demos` x `frames` demo
// frames from a scratch store to a scratch HDF5 file, both removed afterwards.
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>

#include "app/bench/bench.hpp"
#include "app/common/error.hpp"
#include "app/dataset/robomimic.hpp"
#include "db/store.hpp"

namespace bc::app {
namespace {

void RemoveFiles(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix, ec);
}

/// A frame shaped like a camera's: a smooth gradient, a moving blob and
/// sensor noise (xorshift), so gzip sees what it would on real demos.
void FillFrame(Frame& f, int demo, int index, std::uint64_t& rng) {
  const int cx = (index * 2 + demo * 7) % kFrameSide;
  for (int r = 0; r < kFrameSide; ++r) {
    for (int c = 0; c < kFrameSide; ++c) {
      rng ^= rng << 13;
      rng ^= rng >> 7;
      rng ^= rng << 17;
      const int noise = static_cast<int>(rng % 7) - 3;
      const bool blob = (r - 32) * (r - 32) + (c - cx) * (c - cx) < 120;
      std::uint8_t* p = f.Pixel(r, c);
      p[0] = static_cast<std::uint8_t>((blob ? 60 : 120 + r) + noise);
      p[1] = static_cast<std::uint8_t>((blob ? 150 : 110 + c / 2) + noise);
      p[2] = static_cast<std::uint8_t>((blob ? 50 : 100 + (r + c) / 4) + noise);
    }
  }
}

}  // namespace

nlohmann::json BenchExport(int demos, int frames, const std::string& dir) {
  const std::string base =
      (std::filesystem::path(dir) / ("bench-export-" + std::to_string(getpid()))).string();
  const std::string db_path = base + ".db";
  const std::string out_path = base + ".hdf5";
  RemoveFiles(db_path);
  std::filesystem::remove(out_path);
  DatasetExported r;
  double seconds = 0.0;
  double load_seconds = 0.0;
  std::size_t loaded = 0;
  std::uintmax_t bytes = 0;
  try {
    db::Store store(db_path);
    std::uint64_t rng = 0x9e3779b97f4a7c15ull;
    FrameRecord frame;
    for (int d = 0; d < demos; ++d) {
      DemoInfo info;
      info.driver = "sim";
      info.operator_name = "bench";
      info.offset = d % 2 == 0 ? -1.0 : 1.0;
      info.placement = PlacementLabel(info.offset);
      auto writer = store.BeginDemo(info, db::FlushPolicy::kBatched);
      for (int i = 0; i < frames; ++i) {
        frame.index = i;
        frame.t_ms = i * kTickMs;
        FillFrame(frame.frame, d, i, rng);
        for (int j = 0; j < kJointCount; ++j) frame.joints[j] = 0.01 * (i + j) - 0.3;
        if (Status s = writer->Append(frame); !s) throw CliError(s.what());
      }
      DemoInfo done = info;
      done.status = DemoStatus::kComplete;
      done.achieved_hz = 10.0;
      if (Status s = writer->Finish(done); !s) throw CliError(s.what());
    }
    // Reading the frames back alone (checksums included), for comparison.
    const auto load_start = std::chrono::steady_clock::now();
    for (const DemoInfo& d : store.ListDemos()) loaded += store.LoadFrames(d.id).size();
    load_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - load_start).count();
    const auto start = std::chrono::steady_clock::now();
    r = ExportDataset(store, DatasetExport{}, out_path);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::error_code ec;
    bytes = std::filesystem::file_size(out_path, ec);
  } catch (...) {
    RemoveFiles(db_path);
    std::filesystem::remove(out_path);
    throw;
  }
  RemoveFiles(db_path);
  std::filesystem::remove(out_path);
  const double per_thousand = r.frames > 0 ? seconds * 1e3 / (r.frames / 1000.0) : 0.0;
  return {{"demos", r.demos},
          {"frames", r.frames},
          {"seconds", seconds},
          {"ms_per_1000_frames", per_thousand},
          {"store_load_ms_per_1000_frames",
           loaded > 0 ? load_seconds * 1e3 / (static_cast<double>(loaded) / 1000.0) : 0.0},
          {"bytes", static_cast<std::int64_t>(bytes)},
          {"bytes_per_frame", r.frames > 0 ? static_cast<double>(bytes) / r.frames : 0.0},
          {"what", "store load + obs and next_obs (shuffle+gzip 1) + actions, delta"}};
}

}  // namespace bc::app
