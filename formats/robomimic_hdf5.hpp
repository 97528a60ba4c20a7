#pragma once
// robomimic's HDF5 dataset layout (robomimic docs, "Using Demonstration
// Datasets"; scripts/get_dataset_info.py), written and read with Debian's
// serial HDF5 C library. Plain structs in and out: no store here (app/
// app/dataset/ maps demos to and from the store).
//
//   /data                      attrs total (int64), env_args (JSON string)
//   /data/demo_N               attrs num_samples (int64), provenance attrs
//     obs/wrist_rgb            (T,64,64,3) uint8, chunked per step, shuffle+gzip
//     obs/joint_pos            (T,6) float64, radians
//     next_obs/wrist_rgb       obs shifted by one; the last repeats the final one
//     next_obs/joint_pos
//     actions                  (T,6) float64
//     rewards                  (T,) float64
//     dones                    (T,) int64
//   /mask/<filter key>         (K,) fixed-length byte strings of demo names
//
// Every failure is FormatError with one line naming the file and the problem;
// HDF5's own error stack is never printed.
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/types.hpp"
#include "formats/safetensors.hpp"

namespace bc::formats {

/// Turns HDF5's automatic error printing off and its loading of filter
/// plugins (a file must not make this process load a shared library);
/// idempotent, every entry point below calls it.
void SilenceHdf5Errors();

// What a file may declare (README "What protects the record"). Beyond them
// it is refused before anything it names is allocated; within them a
// dataset must also hold what it declares (no unwritten chunks, no
// external or virtual storage). Reading streams kReadBlockSteps steps at a
// time, so memory is one block plus one chunk, never a demo or a dataset.
inline constexpr std::int64_t kMaxDemoSteps = 10000;       ///< per demo (1000 s at 10 Hz, 123 MB)
inline constexpr std::int64_t kMaxFileSteps = 1000000;     ///< per file (12.3 GB of frames)
inline constexpr std::int64_t kMaxFileDemos = 10000;       ///< demo_N groups per file
inline constexpr std::uint64_t kMaxGroupLinks = 20000;     ///< links in any group
inline constexpr std::size_t kMaxNameBytes = 255;          ///< link names, mask entries
inline constexpr std::uint64_t kMaxAttributes = 256;       ///< attributes per object
inline constexpr std::size_t kMaxStringBytes = 1 << 20;    ///< a string attribute (env_args)
inline constexpr std::size_t kMaxMaskNames = 10000;        ///< names in one filter key
inline constexpr std::size_t kMaxMasks = 64;               ///< filter keys
inline constexpr std::uint64_t kMaxChunkBytes = 16 << 20;  ///< one chunk, uncompressed
inline constexpr std::uint64_t kMaxChunks = 100000;        ///< chunks of one dataset
inline constexpr std::uint64_t kMaxRowValues = 1024;       ///< values per step of `info`'s actions
inline constexpr int kReadBlockSteps = 64;

/// One step of a demo as the reader streams it.
struct RobomimicStep {
  int index = 0;
  const Frame* frame = nullptr;
  Joints joints{};
  Joints action{};
};

/// One demonstration as the file holds it.
struct RobomimicDemo {
  std::string name;             ///< "demo_0"
  std::vector<Frame> frames;    ///< obs/<image key>, T of them
  std::vector<Joints> joints;   ///< obs/<joint key>, T of them, radians
  std::vector<Joints> actions;  ///< T of them
  bool success = false;         ///< reward 1 at the last step (else all 0)
  /// Attributes of the demo group besides num_samples: strings, integers
  /// and reals (others are left out when reading).
  nlohmann::json attrs = nlohmann::json::object();
};

/// Writes a new file at `path` (truncating it; the caller writes to a
/// temporary and renames). Demos are written one at a time, so memory holds
/// one demo.
class RobomimicWriter {
 public:
  /// `data_attrs` are written on /data besides total (e.g. env_args as a
  /// JSON string, action_rep).
  RobomimicWriter(const std::string& path, const nlohmann::json& data_attrs, int gzip_level = 1);
  ~RobomimicWriter();
  RobomimicWriter(const RobomimicWriter&) = delete;
  RobomimicWriter& operator=(const RobomimicWriter&) = delete;

  /// Writes /data/<demo.name>. frames, joints and actions must have the same
  /// size T >= 1.
  void Add(const RobomimicDemo& demo);
  /// Writes /data.total, the filter keys under /mask and closes the file.
  void Finish(const std::map<std::string, std::vector<std::string>>& masks);

 private:
  struct Impl;
  Impl* impl_;
};

/// A dataset's shape and element type, for `dataset info`.
struct KeyShape {
  std::string key;  ///< "obs/wrist_rgb", "actions", ...
  std::vector<std::uint64_t> shape;
  std::string dtype;  ///< numpy-style: uint8, float32, float64, int64, |S7, ...
};

/// What the file says at the top: no frame is read.
struct RobomimicSummary {
  std::int64_t total = 0;          ///< /data.total, or the sum of num_samples when absent
  std::string env_args;            ///< the JSON string as stored ("" when absent)
  std::vector<std::string> demos;  ///< demo_N by N
  std::map<std::string, std::int64_t> samples;  ///< num_samples (or actions' length) per demo
  std::map<std::string, std::vector<std::string>> masks;  ///< filter key -> demo names
  nlohmann::json data_attrs = nlohmann::json::object();   ///< every readable /data attribute
};

/// Which obs keys hold the image and the joints of a demo.
struct ImportKeys {
  std::string image;   ///< "" = wrist_rgb, else the only (T,64,64,3) uint8 key
  std::string joints;  ///< "" = joint_pos, else the only (T,6) real key
};

/// The obs keys a demo is read with and its length, once checked.
struct DemoLayout {
  std::string image_key;
  std::string joint_key;
  int samples = 0;
};

/// How long a reader's probe (a child process that reads the file's
/// metadata first, because HDF5 1.10 crashes or loops on some damaged files)
/// may take before the file is refused. 30 s unless set; the fuzz targets
/// and tests set less.
inline constexpr std::chrono::milliseconds kDefaultProbeLimit{30000};
void SetProbeLimit(std::chrono::milliseconds limit);

/// Reads a robomimic file. Opening reads the summary; Check and Read look at
/// one demo.
class RobomimicReader {
 public:
  explicit RobomimicReader(const std::string& path);
  ~RobomimicReader();
  RobomimicReader(const RobomimicReader&) = delete;
  RobomimicReader& operator=(const RobomimicReader&) = delete;

  const RobomimicSummary& summary() const;
  /// Every dataset of the demo (obs/..., next_obs/..., actions, ...), by name.
  std::vector<KeyShape> Shapes(const std::string& demo) const;
  /// Finds the image and joint keys and checks the shapes and types the
  /// station needs: (T,64,64,3) uint8 image, (T,6) real joints and actions,
  /// T >= 1. FormatError "demo_3/obs/wrist_rgb is 84x84x3, need 64x64x3".
  DemoLayout Check(const std::string& demo, const ImportKeys& keys = {}) const;
  /// Reads the demo as Check found it; refuses non-finite joints or actions.
  /// Attributes are read into attrs; success is a reward of 1 at the last step
  /// (no rewards dataset: false). Holds the whole demo: for tests and small
  /// files; importing streams with ForEachStep.
  RobomimicDemo Read(const std::string& demo, const DemoLayout& layout) const;
  /// The demo's attributes and success, without its steps (frames etc. empty).
  RobomimicDemo ReadMeta(const std::string& demo) const;
  /// Calls `visit` for steps 0..T-1 in order, reading kReadBlockSteps at a
  /// time; refuses a non-finite joint or action (naming demo and step). The
  /// frame pointer is valid during the call only.
  void ForEachStep(const std::string& demo, const DemoLayout& layout,
                   const std::function<void(const RobomimicStep&)>& visit) const;
  /// min and max over every demo's actions (get_dataset_info's "action
  /// min/max"), streamed; each actions dataset is checked as Check checks
  /// the station's (steps, values per step, storage held).
  std::pair<double, double> ActionRange() const;

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace bc::formats
