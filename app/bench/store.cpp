// Store benchmark: bulk append of demo frames through DemoWriter and loading
// them back, in a scratch file that is removed afterwards.
#include "db/store.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <span>
#include <string>

#include "app/bench/bench.hpp"
#include "app/common/error.hpp"
#include "db/frame_checksum.hpp"

namespace bc::app {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void RemoveStoreFiles(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix, ec);
}

/// Appends `demos` x `frames` distinct frames committed as `flush` says;
/// returns the seconds taken.
double AppendDemos(db::Store& store, int demos, int frames, db::FlushPolicy flush) {
  FrameRecord frame;
  DemoInfo info;
  info.driver = "sim";
  info.operator_name = "bench";
  const auto start = std::chrono::steady_clock::now();
  for (int d = 0; d < demos; ++d) {
    info.offset = d % 2 == 0 ? -1.0 : 1.0;
    info.placement = PlacementLabel(info.offset);
    auto writer = store.BeginDemo(info, flush);
    for (int i = 0; i < frames; ++i) {
      frame.index = i;
      frame.t_ms = i * kTickMs;
      frame.frame.rgb[static_cast<std::size_t>(d * frames + i) % kFrameBytes] ^= 0x5a;
      for (int j = 0; j < kJointCount; ++j) frame.joints[j] = 0.01 * (i + j);
      if (Status s = writer->Append(frame); !s) throw CliError(s.what());
    }
    DemoInfo done = info;
    done.status = DemoStatus::kComplete;
    done.achieved_hz = 10.0;
    if (Status s = writer->Finish(done); !s) throw CliError(s.what());
  }
  return SecondsSince(start);
}

double PerSecond(double count, double seconds) { return seconds > 0 ? count / seconds : 0.0; }

/// Byte-wise FNV-1a, 64 bits (the weights' checksum), for comparison only.
std::uint64_t Fnv1aBytes(std::span<const std::uint8_t> bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::uint8_t b : bytes) {
    h ^= b;
    h *= 1099511628211ull;
  }
  return h;
}

/// Nanoseconds per frame of `checksum` over `frames` distinct 12,288-byte
/// frames; the results are folded into `sink` so nothing is optimised away.
template <typename Checksum>
double NsPerFrame(Checksum checksum, int frames, std::uint64_t& sink) {
  Frame frame;
  for (int p = 0; p < kFrameBytes; ++p) frame.rgb[p] = static_cast<std::uint8_t>(p * 31 + 7);
  const std::span<const std::uint8_t> bytes(frame.rgb.data(), frame.rgb.size());
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) {
    frame.rgb[static_cast<std::size_t>(i) % kFrameBytes] ^= 0x5a;
    sink ^= checksum(bytes);
  }
  return SecondsSince(start) * 1e9 / frames;
}

}  // namespace

nlohmann::json BenchStore(int demos, int frames, const std::string& dir) {
  const std::string path =
      (std::filesystem::path(dir) / ("bench-store-" + std::to_string(getpid()) + ".db")).string();
  const double total = static_cast<double>(demos) * frames;
  RemoveStoreFiles(path);
  double batched_s = 0.0;
  double load_s = 0.0;
  std::int64_t loaded = 0;
  {
    // Bulk import (simulated collection) commits in groups ...
    db::Store store(path);
    batched_s = AppendDemos(store, demos, frames, db::FlushPolicy::kBatched);
    const auto start = std::chrono::steady_clock::now();
    for (const DemoInfo& d : store.ListDemos()) {
      loaded += static_cast<std::int64_t>(store.LoadFrames(d.id).size());
    }
    load_s = SecondsSince(start);
  }
  std::error_code ec;
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  RemoveStoreFiles(path);
  double every_frame_s = 0.0;
  {
    // ... recording at 10 Hz commits every frame.
    db::Store store(path);
    every_frame_s = AppendDemos(store, demos, frames, db::FlushPolicy::kEveryFrame);
  }
  RemoveStoreFiles(path);
  // The frame checksum every append and load computes (db/frame_checksum.hpp).
  std::uint64_t sink = 0;
  const auto keep = [](std::uint64_t v) {
    volatile std::uint64_t kept = v;  // the checksums must be computed
    (void)kept;
  };
  const int checksum_frames = std::max(1000, static_cast<int>(total));
  const double xxh64_ns = NsPerFrame(db::FrameChecksum, checksum_frames, sink);
  const double fnv_ns = NsPerFrame(Fnv1aBytes, checksum_frames, sink);
  keep(sink);
  return {{"append_frames_per_s", PerSecond(total, batched_s)},
          {"frame_checksum", "xxh64"},
          {"frame_checksum_ns", xxh64_ns},
          {"frame_checksum_fnv1a_bytewise_ns", fnv_ns},
          {"append_every_frame_commit_frames_per_s", PerSecond(total, every_frame_s)},
          {"load_frames_per_s", PerSecond(static_cast<double>(loaded), load_s)},
          {"frames", loaded},
          {"demos", demos},
          {"bytes", ec ? std::int64_t{0} : static_cast<std::int64_t>(bytes)}};
}

}  // namespace bc::app
