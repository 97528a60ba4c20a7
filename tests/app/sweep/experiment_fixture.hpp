#pragma once
// Shared by the experiment tests: a scratch folder per test and a tiny sweep.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "app/sweep/experiment.hpp"

namespace bc::app::testing {

class ExperimentFixture : public ::testing::Test {
 protected:
  explicit ExperimentFixture(std::string tag) : tag_(std::move(tag)) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("bc-" + tag_ + "-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string DbPath() const { return (dir_ / "store.db").string(); }

  /// Counts {2, 4} x {delta, position}, one epoch of at least 5 steps.
  static ExperimentConfig Tiny() {
    ExperimentConfig c = ExperimentConfig::Quick();
    c.epochs = 1;
    c.min_steps = 5;
    return c;
  }

  std::string tag_;
  std::filesystem::path dir_;
};

}  // namespace bc::app::testing
