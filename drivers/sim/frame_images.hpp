#pragma once
// Writing frames for people to look at: one frame as a PNG, or a contact
// sheet of every k-th frame with its index. Pixels are upscaled with
// INTER_NEAREST so the 64x64 pixels stay visible. Throws std::runtime_error
// when the file cannot be written. Allocates (not for the loops). The Encode*
// forms return the PNG bytes, for callers that write files their own way
// (the station writes every file through app/common/output_file.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include "engine/types.hpp"

namespace bc::sim {

/// Writes `frame` (RGB) to `path` (PNG), each pixel as a scale x scale block.
void WriteFramePng(const Frame& frame, const std::string& path, int scale = 4);

/// Frames 0, k, 2k, ... in a grid (up to 8 per row), each upscaled 3x and
/// labelled with its frame index.
void WriteContactSheet(const std::vector<Frame>& frames, int every_k, const std::string& path);

/// The PNG bytes of WriteFramePng and WriteContactSheet.
std::vector<std::uint8_t> EncodeFramePng(const Frame& frame, int scale = 4);
std::vector<std::uint8_t> EncodeContactSheet(const std::vector<Frame>& frames, int every_k);

}  // namespace bc::sim
