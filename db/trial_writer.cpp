#include "db/trial_writer.hpp"

#include "db/rows.hpp"

namespace bc::db {

TrialWriter::TrialWriter(Connection& db, std::int64_t id, FlushPolicy policy)
    : db_(db),
      id_(id),
      insert_(db,
              "INSERT INTO trial_steps (trial_id, idx, t_ms, j0, j1, j2, j3, j4, j5,"
              " c0, c1, c2, c3, c4, c5, has_truth, centre_x, centre_y, visible, frame)"
              " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"),
      commits_(db, policy) {}

TrialWriter::~TrialWriter() {
  if (finished_) return;
  try {
    commits_.Flush();
    Statement st(db_,
                 "UPDATE trials SET outcome = 'failure', reason = ?, ended_ms = ?, fault = ?"
                 " WHERE id = ? AND outcome = 'running'");
    st.AddAll(ToString(FailureReason::kAborted), NowMs(), "trial ended without Finish", id_).Run();
  } catch (const StoreError&) {
    // The row stays `running`; db check reports it once this process ends.
  }
}

Status TrialWriter::AppendStep(const TrialStep& step) {
  if (finished_) return Status::Fault("trial " + std::to_string(id_) + " already finished");
  return commits_.Row([&] {
    insert_.Reset();
    insert_.AddAll(id_, step.index, step.t_ms);
    AddJoints(insert_, step.joints);
    AddJoints(insert_, step.command);
    insert_.Add(step.truth.has_value() ? 1 : 0);
    if (step.truth) {
      insert_.AddAll(step.truth->centre_x, step.truth->centre_y, step.truth->visible);
    } else {
      insert_.AddAll(std::nullopt, std::nullopt, std::nullopt);
    }
    if (step.frame) {
      insert_.Add(FrameBytes(*step.frame));
    } else {
      insert_.Add(std::nullopt);
    }
    insert_.Run();  // kEveryFrame: autocommit, one WAL commit per step, no fsync
  });
}

Status TrialWriter::Finish(const TrialInfo& final_info) {
  if (finished_) return Status::Fault("trial " + std::to_string(id_) + " already finished");
  if (final_info.outcome == TrialOutcome::kRunning) {
    return Status::Fault("trial " + std::to_string(id_) + " cannot finish as running");
  }
  try {
    Transaction tx(db_);
    Statement st(db_,
                 "UPDATE trials SET ended_ms = ?, outcome = ?, reason = ?, scorer = ?, fault = ?,"
                 " notes = ? WHERE id = ?");
    st.AddAll(final_info.ended_ms, ToString(final_info.outcome), ToString(final_info.reason),
              final_info.scorer, final_info.fault, final_info.notes, id_)
        .Run();
    Statement clear(db_, "DELETE FROM trial_closures WHERE trial_id = ?");
    clear.Add(id_).Run();
    InsertClosures(db_, id_, final_info.closures);
    tx.Commit();
    commits_.Flush();
  } catch (const StoreError& e) {
    return Status::Fault(e.what());
  }
  finished_ = true;
  return Status::Ok();
}

}  // namespace bc::db
