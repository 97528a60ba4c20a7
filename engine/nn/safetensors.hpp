#pragma once
// .safetensors files: 8-byte little-endian header length N, N bytes of JSON
// {"name": {"dtype": "F32", "shape": [..], "data_offsets": [begin, end]}, ...,
//  "__metadata__": {"key": "string", ...}}, then the raw little-endian data
// (offsets relative to its start). Models use the tensor names of
// shared/bench/torch_ref.py's Policy state_dict (network.hpp TorchTensors),
// so a file written here loads with Policy.load_state_dict and vice versa.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engine/records.hpp"

namespace bc::nn {

struct SafeTensor {
  std::string dtype;  ///< "F32" or "U8" (the only ones the station writes)
  std::vector<std::int64_t> shape;
  std::vector<std::uint8_t> bytes;    ///< raw little-endian data
  std::vector<float> Floats() const;  ///< throws unless dtype is F32
};

struct SafetensorsFile {
  std::vector<std::pair<std::string, SafeTensor>> tensors;  ///< in header order
  std::map<std::string, std::string> metadata;
  const SafeTensor* Find(const std::string& name) const;
};

/// Throws std::runtime_error naming the file and the problem (bad header
/// length, malformed JSON, unknown dtype, bad offsets, truncated data).
SafetensorsFile ReadSafetensors(const std::string& path);
/// Throws std::runtime_error when the file cannot be written.
void WriteSafetensors(const std::string& path, const SafetensorsFile& file);

SafeTensor F32Tensor(std::vector<std::int64_t> shape, const float* data);

/// Writes the model's weights under PyTorch's names and layout, with
/// hyper-parameters, normalisation and representation as "bc.*" metadata.
void ExportSafetensors(const ModelRecord& model, const std::string& path);
/// Reads a model written by ExportSafetensors or by PyTorch (a Policy
/// state_dict). Sizes come from the tensor shapes; without "bc.*" metadata the
/// model is a delta model with identity normalisation and H = 20, said in
/// notes. Throws std::runtime_error on a missing tensor, a wrong shape or
/// dtype, or bad metadata.
ModelRecord ImportSafetensors(const std::string& path);

}  // namespace bc::nn
