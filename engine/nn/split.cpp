#include "engine/nn/split.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/nn/rng.hpp"

namespace bc::nn {

namespace {

// Sorted by id first, so the result does not depend on the input order.
std::vector<std::int64_t> BalancedOrder(std::vector<DemoKey> keys, std::uint64_t seed) {
  std::sort(keys.begin(), keys.end(),
            [](const DemoKey& a, const DemoKey& b) { return a.id < b.id; });
  for (std::size_t i = 1; i < keys.size(); ++i) {
    if (keys[i].id == keys[i - 1].id) {
      throw std::invalid_argument("demo " + std::to_string(keys[i].id) + " is listed twice");
    }
  }
  std::vector<std::int64_t> left, right;
  for (const DemoKey& k : keys) (k.offset < 0 ? left : right).push_back(k.id);
  Rng rng(seed);
  rng.Shuffle(left);
  rng.Shuffle(right);
  std::vector<std::int64_t> out;
  for (std::size_t i = 0; i < std::max(left.size(), right.size()); ++i) {
    if (i < left.size()) out.push_back(left[i]);
    if (i < right.size()) out.push_back(right[i]);
  }
  return out;
}

}  // namespace

DemoSplit SplitDemos(std::span<const DemoKey> demos, std::uint64_t seed) {
  const int n = static_cast<int>(demos.size());
  if (n < 3) {
    throw std::invalid_argument("need at least 3 demos to split into train/val/test, have " +
                                std::to_string(n));
  }
  const std::vector<std::int64_t> order =
      BalancedOrder(std::vector<DemoKey>(demos.begin(), demos.end()), seed);
  const int held = std::max(1, static_cast<int>(std::lround(n / 10.0)));
  DemoSplit s;
  s.seed = seed;
  s.test.assign(order.begin(), order.begin() + held);
  s.val.assign(order.begin() + held, order.begin() + 2 * held);
  s.train.assign(order.begin() + 2 * held, order.end());
  return s;
}

std::vector<std::int64_t> SampleTrainingSet(const DemoSplit& split, std::span<const DemoKey> demos,
                                            int n, std::uint64_t seed) {
  if (n < 1 || n > static_cast<int>(split.train.size())) {
    throw std::invalid_argument("cannot draw " + std::to_string(n) + " training demos from " +
                                std::to_string(split.train.size()) + " in the train split");
  }
  std::vector<DemoKey> train;
  for (const std::int64_t id : split.train) {
    const auto it =
        std::find_if(demos.begin(), demos.end(), [&](const DemoKey& k) { return k.id == id; });
    if (it == demos.end()) {
      throw std::invalid_argument("train demo " + std::to_string(id) + " is not in the dataset");
    }
    train.push_back(*it);
  }
  std::vector<std::int64_t> order = BalancedOrder(std::move(train), seed ^ 0x5eed5a3b1eULL);
  order.resize(n);
  return order;
}

}  // namespace bc::nn
