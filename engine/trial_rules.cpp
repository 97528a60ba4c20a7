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

std::optional<SettleMeasure> MeasureSettle(const std::vector<TrialStep>& steps, int at,
                                           const SuccessRule& rule) {
  if (at < rule.settle_ticks || at >= static_cast<int>(steps.size())) return std::nullopt;
  const int first = at - rule.settle_ticks;
  bool horns = rule.settle_on == SettleOn::kHorns;
  for (int t = first; horns && t <= at; ++t) horns = steps[t].truth && steps[t].truth->horns;
  const auto angles = [&](int t) -> const Joints& {
    return horns ? *steps[t].truth->horns : steps[t].joints;
  };
  SettleMeasure m;
  m.on = horns ? SettleOn::kHorns : SettleOn::kCommands;
  for (int t = first; t < at; ++t) {
    for (int j = 0; j < kGripper; ++j) {
      const double step = std::abs(angles(t + 1)[j] - angles(t)[j]);
      if (step > m.step_rad) {
        m.step_rad = step;
        m.joint = j;
      }
    }
  }
  return m;
}

bool IsSettled(const std::vector<TrialStep>& steps, int at, const SuccessRule& rule) {
  const std::optional<SettleMeasure> m = MeasureSettle(steps, at, rule);
  return m && m->step_rad <= rule.settle_step_rad;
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

namespace {
// What the rule measured at the closure at position `at` (-1: not in the log).
ClosureJudgement Judge(const std::vector<TrialStep>& steps, int at, const SuccessRule& rule) {
  ClosureJudgement j;
  j.settled_on = rule.settle_on;  // until measured: the window may not be complete
  if (at < 0) return j;
  if (const auto& truth = steps[at].truth) {
    j.dx_px = truth->centre_x - kImageCentrePx;
    j.dy_px = truth->centre_y - kImageCentrePx;
    j.visible = truth->visible;
  }
  if (const std::optional<SettleMeasure> m = MeasureSettle(steps, at, rule)) {
    j.settle_step_rad = m->step_rad;
    j.settle_joint = m->joint;
    j.settled_on = m->on;
  }
  return j;
}
}  // namespace

TrialScore ScoreTrial(const std::vector<TrialStep>& steps, TrialEnd end, const SuccessRule& rule) {
  TrialScore score = ScoreCommon(steps, end);
  if (score.closures.empty() || end != TrialEnd::kRan) return score;
  const int at = PositionOf(steps, score.closures.front().step);
  score.judgement = Judge(steps, at, rule);
  if (score.reason != FailureReason::kNone) return score;
  // Settled as IsSettled says, from the window Judge measured.
  const auto& settle = score.judgement->settle_step_rad;
  const bool centred = at >= 0 && steps[at].truth && IsCentred(*steps[at].truth, rule);
  if (!centred) {
    score.reason = FailureReason::kNotCentred;
  } else if (!settle || *settle > rule.settle_step_rad) {
    score.reason = FailureReason::kNotSettled;
  } else {
    score.outcome = TrialOutcome::kSuccess;
  }
  return score;
}

TrialScore ScoreTrialByOperator(const std::vector<TrialStep>& steps, bool operator_says_settled,
                                TrialEnd end) {
  TrialScore score = ScoreCommon(steps, end);
  if (!score.closures.empty() && end == TrialEnd::kRan) {
    SuccessRule commands;
    commands.settle_on = SettleOn::kCommands;
    score.judgement = Judge(steps, PositionOf(steps, score.closures.front().step), commands);
  }
  if (score.reason != FailureReason::kNone) return score;
  if (operator_says_settled) {
    score.outcome = TrialOutcome::kSuccess;
  } else {
    score.reason = FailureReason::kNotSettled;
  }
  return score;
}

}  // namespace bc
