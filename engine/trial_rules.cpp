#include "engine/trial_rules.hpp"

#include <algorithm>
#include <cmath>

namespace bc {

ClosureDetector::ClosureDetector(double initial_gripper)
    : closed_(initial_gripper >= kGripperCloseAbove) {}

bool ClosureDetector::Update(double gripper) {
  if (!closed_ && gripper >= kGripperCloseAbove) {
    closed_ = true;
    return true;
  }
  if (closed_ && gripper < kGripperOpenBelow) closed_ = false;
  return false;
}

std::vector<ClosureEvent> FindClosures(const std::vector<TrialStep>& steps) {
  std::vector<ClosureEvent> out;
  if (steps.empty()) return out;
  ClosureDetector detector(steps.front().joints[kGripper]);
  for (const TrialStep& s : steps) {
    if (detector.Update(s.joints[kGripper])) out.push_back({s.index, s.t_ms});
  }
  return out;
}

bool IsCentred(const GroundTruth& truth, const SuccessRule& rule) {
  return std::abs(truth.centre_x - kImageCentrePx) <= rule.centre_tolerance_px &&
         std::abs(truth.centre_y - kImageCentrePx) <= rule.centre_tolerance_px &&
         truth.visible >= rule.min_visible;
}

bool IsSettled(const std::vector<TrialStep>& steps, int at, const SuccessRule& rule) {
  if (at < rule.settle_ticks || at >= static_cast<int>(steps.size())) return false;
  for (int t = at - rule.settle_ticks; t < at; ++t) {
    for (int j = 0; j < kGripper; ++j) {
      if (std::abs(steps[t + 1].joints[j] - steps[t].joints[j]) > rule.settle_step_rad) {
        return false;
      }
    }
  }
  return true;
}

namespace {
int PositionOf(const std::vector<TrialStep>& steps, int step_index) {
  for (int i = 0; i < static_cast<int>(steps.size()); ++i) {
    if (steps[i].index == step_index) return i;
  }
  return -1;
}

TrialScore ScoreCommon(const std::vector<TrialStep>& steps, TrialEnd end) {
  TrialScore score;
  score.closures = FindClosures(steps);
  if (end == TrialEnd::kFault) {
    score.reason = FailureReason::kFault;
  } else if (end == TrialEnd::kAborted) {
    score.outcome = TrialOutcome::kAborted;
    score.reason = FailureReason::kAborted;
  } else if (end == TrialEnd::kEstopped) {
    score.outcome = TrialOutcome::kEstopped;
    score.reason = FailureReason::kEstop;
  } else if (score.closures.empty()) {
    score.reason = FailureReason::kNoClosure;
  } else if (score.closures.size() > 1) {
    score.reason = FailureReason::kRepeatedClosure;
  }
  return score;
}
}  // namespace

TrialScore ScoreTrial(const std::vector<TrialStep>& steps, TrialEnd end, const SuccessRule& rule) {
  TrialScore score = ScoreCommon(steps, end);
  if (score.reason != FailureReason::kNone) return score;
  const int at = PositionOf(steps, score.closures.front().step);
  const bool centred = at >= 0 && steps[at].truth && IsCentred(*steps[at].truth, rule);
  if (centred && IsSettled(steps, at, rule)) {
    score.outcome = TrialOutcome::kSuccess;
  } else {
    score.reason = FailureReason::kEarlyClosure;
  }
  return score;
}

TrialScore ScoreTrialByOperator(const std::vector<TrialStep>& steps, bool operator_says_settled,
                                TrialEnd end) {
  TrialScore score = ScoreCommon(steps, end);
  if (score.reason != FailureReason::kNone) return score;
  if (operator_says_settled) {
    score.outcome = TrialOutcome::kSuccess;
  } else {
    score.reason = FailureReason::kEarlyClosure;
  }
  return score;
}

}  // namespace bc
