#pragma once
// Demo split 80/10/10 by demo, balanced by placement (left = offset < 0,
// right = offset >= 0), and nested training sets drawn from the train part.
// Both are pure functions of (the set of demos, seed): the same dataset and
// seed give the same val and test demos whatever order the demos come in.
#include <cstdint>
#include <span>
#include <vector>

namespace bc::nn {

struct DemoKey {
  std::int64_t id = 0;
  double offset = 0.0;  ///< placement; < 0 left, >= 0 right
};

struct DemoSplit {
  std::vector<std::int64_t> train, val, test;  ///< demo ids
  std::uint64_t seed = 0;
};

/// Shuffles left and right demos separately (seeded), interleaves them
/// L, R, L, R, ... (the rest of the larger side at the end), then takes test =
/// the first max(1, round(N/10)), val = the next max(1, round(N/10)), train =
/// the rest. Throws std::invalid_argument (one line) for fewer than 3 demos or
/// duplicate ids.
DemoSplit SplitDemos(std::span<const DemoKey> demos, std::uint64_t seed);

/// The first n of the split's train demos in a seeded balanced order
/// (interleaved left/right as above), so SampleTrainingSet(.., 2, s) is a
/// prefix of SampleTrainingSet(.., 4, s). Throws std::invalid_argument when n
/// < 1 or n exceeds the train part.
std::vector<std::int64_t> SampleTrainingSet(const DemoSplit& split, std::span<const DemoKey> demos,
                                            int n, std::uint64_t seed);

}  // namespace bc::nn
