#include "db/rejudge.hpp"

#include <string>
#include <vector>

#include "db/rows.hpp"
#include "engine/trial_rules.hpp"

namespace bc::db {

void RejudgeStoredTrials(Connection& db) {
  struct Row {
    std::int64_t id;
    bool automatic, success;
    std::string reason;
  };
  std::vector<Row> rows;
  {
    Statement st(db,
                 "SELECT id, scorer, outcome, reason FROM trials t"
                 " WHERE outcome IN ('success', 'failure')"
                 " AND reason IN ('', 'early_closure', 'repeated_closure')"
                 " AND EXISTS (SELECT 1 FROM trial_closures c WHERE c.trial_id = t.id)");
    while (st.Step()) {
      rows.push_back({st.Int(0), st.Text(1) == "auto", st.Text(2) == "success", st.Text(3)});
    }
  }
  SuccessRule legacy;  // the tolerances every store before schema 8 was scored with
  legacy.settle_on = SettleOn::kCommands;
  Statement update(db,
                   "UPDATE trials SET reason = ?, rule_centre_px = ?, rule_min_visible = ?,"
                   " rule_settle_ticks = ?, rule_settle_rad = ?, rule_settle_on = ?,"
                   " closure_dx = ?, closure_dy = ?, closure_visible = ?, settle_step = ?,"
                   " settle_joint = ?, settled_on = ? WHERE id = ?");
  for (const Row& r : rows) {
    const std::vector<TrialStep> steps = ReadTrialSteps(db, r.id, false);
    const TrialScore score = r.automatic ? ScoreTrial(steps, TrialEnd::kRan, legacy)
                                         : ScoreTrialByOperator(steps, r.success, TrialEnd::kRan);
    std::string reason = r.reason;
    const bool split =
        score.reason == FailureReason::kNotCentred || score.reason == FailureReason::kNotSettled;
    if (r.reason == ToString(FailureReason::kEarlyClosure) && split) {
      reason = std::string(ToString(score.reason));
    }
    update.Reset();
    update.Add(reason);
    AddTrialJudgement(update, r.automatic ? std::optional<SuccessRule>(legacy) : std::nullopt,
                      score.judgement);
    update.Add(r.id).Run();
  }
}

}  // namespace bc::db
