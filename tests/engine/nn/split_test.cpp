#include "engine/nn/split.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

namespace bc::nn {
namespace {

std::vector<DemoKey> Dataset(int n) {
  std::vector<DemoKey> d;
  for (int i = 0; i < n; ++i) d.push_back({100 + i, i % 2 ? 1.0 : -1.0});
  return d;
}

int Lefts(const std::vector<std::int64_t>& ids, const std::vector<DemoKey>& d) {
  int n = 0;
  for (auto id : ids)
    for (const auto& k : d)
      if (k.id == id && k.offset < 0) ++n;
  return n;
}

TEST(NnSplit, EightyTenTenBalancedDisjointAndComplete) {
  const auto d = Dataset(80);
  const DemoSplit s = SplitDemos(d, 7);
  EXPECT_EQ(s.train.size(), 64u);
  EXPECT_EQ(s.val.size(), 8u);
  EXPECT_EQ(s.test.size(), 8u);
  EXPECT_EQ(Lefts(s.val, d), 4);
  EXPECT_EQ(Lefts(s.test, d), 4);
  EXPECT_EQ(Lefts(s.train, d), 32);
  std::set<std::int64_t> all(s.train.begin(), s.train.end());
  all.insert(s.val.begin(), s.val.end());
  all.insert(s.test.begin(), s.test.end());
  EXPECT_EQ(all.size(), 80u);
}

TEST(NnSplit, FixedForDatasetAndSeedWhateverTheOrder) {
  auto d = Dataset(30);
  const DemoSplit a = SplitDemos(d, 3);
  std::reverse(d.begin(), d.end());
  const DemoSplit b = SplitDemos(d, 3);
  EXPECT_EQ(a.val, b.val);
  EXPECT_EQ(a.test, b.test);
  EXPECT_EQ(a.train, b.train);
  EXPECT_NE(SplitDemos(d, 4).test, a.test);
}

TEST(NnSplit, TrainingSetsAreNestedAndBalanced) {
  const auto d = Dataset(80);
  const DemoSplit s = SplitDemos(d, 1);
  const auto two = SampleTrainingSet(s, d, 2, 9);
  const auto four = SampleTrainingSet(s, d, 4, 9);
  const auto all = SampleTrainingSet(s, d, 64, 9);
  EXPECT_TRUE(std::equal(two.begin(), two.end(), four.begin()));
  EXPECT_TRUE(std::equal(four.begin(), four.end(), all.begin()));
  EXPECT_EQ(Lefts(two, d), 1);
  EXPECT_EQ(Lefts(four, d), 2);
  for (auto id : all) EXPECT_NE(std::find(s.train.begin(), s.train.end(), id), s.train.end());
}

TEST(NnSplit, TooFewDemosOrTooLargeASampleThrow) {
  EXPECT_THROW(SplitDemos(Dataset(2), 0), std::invalid_argument);
  const auto d = Dataset(10);
  const DemoSplit s = SplitDemos(d, 0);
  EXPECT_THROW(SampleTrainingSet(s, d, 9, 0), std::invalid_argument);
  EXPECT_THROW(SampleTrainingSet(s, d, 0, 0), std::invalid_argument);
}

}  // namespace
}  // namespace bc::nn
