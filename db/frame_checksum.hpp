#pragma once
// The checksum stored with every frame (demo frames and trial-step frames).
//
// XXH64 (seed 0), written out here after the published algorithm: four
// independent 64-bit lanes over 32-byte stripes, so the multiplies pipeline
// instead of forming one dependent chain as byte-wise FNV-1a does (one
// multiply per byte). On a 12,288-byte frame it costs about a microsecond
// (`bcstation bench --only store` prints frame_checksum_ns beside byte-wise
// FNV-1a). It detects flipped and overwritten bytes; it is not a defence
// against someone forging a frame.
#include <cstdint>
#include <span>

namespace bc::db {

/// XXH64 of `bytes` with seed 0; equal to the reference implementation's
/// XXH64(data, size, 0). Thread-safe, allocates nothing.
std::uint64_t FrameChecksum(std::span<const std::uint8_t> bytes);

}  // namespace bc::db
