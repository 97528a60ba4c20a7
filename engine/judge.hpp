#pragma once
// Who scores a trial (DESIGN.md): ground truth in the simulator, the
// operator's key on hardware. The closure count is automatic either way.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/records.hpp"
#include "engine/trial_rules.hpp"

namespace bc {

class Judge {
 public:
  virtual ~Judge() = default;
  /// Ground truth for the step about to be stored (nullopt on hardware).
  virtual std::optional<GroundTruth> Observe() = 0;
  virtual TrialScore Score(const std::vector<TrialStep>& steps, TrialEnd end) = 0;
  /// Stored as the trial's scorer: "auto" or "operator".
  virtual std::string Scorer() const = 0;
  /// The rule an automatic judge applies, stored with the trial; empty for
  /// the operator's judgement.
  virtual std::optional<SuccessRule> Rule() const = 0;
};

/// Scores from ground truth with the SuccessRule.
class GroundTruthJudge final : public Judge {
 public:
  explicit GroundTruthJudge(std::function<GroundTruth()> truth, SuccessRule rule = {})
      : truth_(std::move(truth)), rule_(rule) {}
  std::optional<GroundTruth> Observe() override { return truth_(); }
  TrialScore Score(const std::vector<TrialStep>& steps, TrialEnd end) override {
    return ScoreTrial(steps, end, rule_);
  }
  std::string Scorer() const override { return "auto"; }
  std::optional<SuccessRule> Rule() const override { return rule_; }

 private:
  std::function<GroundTruth()> truth_;
  SuccessRule rule_;
};

/// Asks the operator "settled on the plant?" once, at the end, but only when
/// exactly one closure happened and the trial ran to its end (otherwise the outcome is
/// automatic and no question is asked).
class OperatorJudge final : public Judge {
 public:
  explicit OperatorJudge(std::function<bool()> ask_settled) : ask_(std::move(ask_settled)) {}
  std::optional<GroundTruth> Observe() override { return std::nullopt; }
  TrialScore Score(const std::vector<TrialStep>& steps, TrialEnd end) override {
    const bool one = FindClosures(steps).size() == 1;
    const bool settled = one && end == TrialEnd::kRan && ask_();
    return ScoreTrialByOperator(steps, settled, end);
  }
  std::string Scorer() const override { return "operator"; }
  std::optional<SuccessRule> Rule() const override { return std::nullopt; }

 private:
  std::function<bool()> ask_;
};

}  // namespace bc
