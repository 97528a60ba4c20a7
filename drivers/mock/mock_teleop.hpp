#pragma once
// A scripted Teleop for loop tests: returns the queued commands in order,
// then `after` forever (by default one that presses Stop); fails the Nth poll on request.
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "engine/teleop.hpp"

namespace bc::mock {

class MockTeleop final : public bc::Teleop {
 public:
  explicit MockTeleop(std::vector<TeleopCommand> script = {},
                      TeleopCommand after = TeleopCommand{{}, kButtonStop})
      : script_(script.begin(), script.end()), after_(after) {}
  Status Poll(TeleopCommand& out) override;
  std::string Describe() const override { return "mock teleop"; }
  void FailPollAt(int n, std::string why = "mock teleop fault") {
    fail_at_ = n;
    why_ = std::move(why);
  }
  int poll_count() const { return polls_; }

 private:
  std::deque<TeleopCommand> script_;
  TeleopCommand after_;
  int polls_ = 0;
  int fail_at_ = 0;
  std::string why_;
};

}  // namespace bc::mock
