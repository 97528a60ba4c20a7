#pragma once
// A cnn4-lstm model as a .safetensors file: the weights under the state_dict
// names and layout of shared/bench/torch_ref.py's Policy (network.hpp
// TorchTensors), so a file written here loads with Policy.load_state_dict and
// vice versa; what the weights alone do not say is "bc.*" metadata:
//
//   bc.arch "cnn4-lstm"   bc.rep "delta"|"position"   bc.history H
//   bc.norm_mean, bc.norm_std  six comma-separated numbers, radians
//   bc.lr, bc.batch, bc.epochs (epochs actually run), bc.seed
//
// Import checks, in this order and before allocating anything sized by the
// file: the layout (safetensors.hpp); the architecture (every tensor present,
// F32, of the shape the sizes read from it imply; sizes within
// kMaxLayerWidth); every metadata value within ModelLimits; then the weights
// (finite). A plain PyTorch state_dict has no bc.* metadata: what it lacks must
// come from ImportOptions (the user says it), never from a default.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/records.hpp"
#include "formats/safetensors.hpp"

namespace bc::formats {

/// Ranges of the values a model file may carry, with the reason.
struct ModelLimits {
  static constexpr int kMaxHistory = 200;       ///< frames: 20 s at 10 Hz, twice a trial
  static constexpr int kMaxBatch = 65536;       ///< windows per Adam step
  static constexpr int kMaxEpochs = 10000000;   ///< --min-steps 1e7 of 1-step epochs
  static constexpr double kMaxLr = 1.0;         ///< Adam step size, (0, 1]
  static constexpr double kMinStd = 1e-6;       ///< rad; the trainer floors at 1e-3
  static constexpr double kMaxStd = 100.0;      ///< rad; joints span about 2 pi
  static constexpr double kMaxAbsMean = 100.0;  ///< rad
};

/// What the user supplies for a file without bc.* metadata. A field the file
/// records must not be given (the file is not overridden).
struct ImportOptions {
  std::optional<ActionRep> rep;
  std::optional<int> history;
  std::optional<Normalisation> norm;
};

/// The fuzzing entry point: a model from a complete file's bytes. Never reads
/// beyond `bytes`; throws only FormatError (one line, no path).
ModelRecord ReadModelFile(std::span<const std::uint8_t> bytes, const ImportOptions& options = {});
/// ReadModelFile of ReadSafetensorsBytes(path); errors start with the path.
ModelRecord ImportSafetensors(const std::string& path, const ImportOptions& options = {});

/// The file's bytes for `model` (bc.epochs = epochs run, one per curve point).
/// Throws FormatError when the weights do not match the hyper-parameters.
std::vector<std::uint8_t> ModelFileBytes(const ModelRecord& model);
/// WriteSafetensors of the same; throws FormatError.
void ExportSafetensors(const ModelRecord& model, const std::string& path);

/// {"mean": [6 numbers], "std": [6 numbers]}, radians, within ModelLimits.
/// Throws FormatError("path: ...").
Normalisation ReadNormalisationJson(const std::string& path);
/// Throws FormatError naming `what` unless `norm` is within ModelLimits.
void CheckNormalisation(const Normalisation& norm, const std::string& what);

}  // namespace bc::formats
