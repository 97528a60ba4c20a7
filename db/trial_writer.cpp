#include "db/trial_writer.hpp"

#include "db/frame_checksum.hpp"
#include "db/rows.hpp"

namespace bc::db {

TrialWriter::TrialWriter(Connection& db, std::int64_t id, FlushPolicy policy)
    : db_(db),
      id_(id),
      insert_(db,
              "INSERT INTO trial_steps (trial_id, idx, t_ms, j0, j1, j2, j3, j4, j5,"
              " c0, c1, c2, c3, c4, c5, has_truth, centre_x, centre_y, visible,"
              " h0, h1, h2, h3, h4, h5, frame, frame_xxh64)"
              " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?,"
              " ?, ?, ?, ?, ?, ?, ?, ?)"),
      commits_(db, policy),
      batched_(policy == FlushPolicy::kBatched) {}

TrialWriter::~TrialWriter() {
  if (finished_) return;
  try {
    commits_.Flush();
  } catch (const StoreError& e) {
    commits_.Note(e);
  }
  if (commits_.store_fault()) {
    EndAfterStoreFault();
    return;
  }
  try {
    Statement st(db_,
                 "UPDATE trials SET outcome = 'aborted', reason = ?, ended_ms = ?, fault = ?"
                 " WHERE id = ? AND outcome = 'running'");
    st.AddAll(ToString(FailureReason::kAborted), NowMs(), "trial ended without Finish", id_).Run();
  } catch (const StoreError&) {
    // The row stays `running`; db check reports it once this process ends.
  }
}

void TrialWriter::EndAfterStoreFault() noexcept {
  // Best effort on a store that just failed. A trial cut by the store is no
  // evidence about the model: aborted (not scored), or removed when none of
  // its steps was committed. If even this fails the row stays `running`
  // and db check reports it once this process ends.
  commits_.LastWord([&] {
    Statement count(db_, "SELECT count(*) FROM trial_steps WHERE trial_id = ?");
    count.Add(id_);
    if (count.Step() && count.Int(0) == 0) {
      Statement del(db_, "DELETE FROM trials WHERE id = ? AND outcome = 'running'");
      del.Add(id_).Run();
      return;
    }
    Statement st(db_,
                 "UPDATE trials SET outcome = 'aborted', reason = ?, ended_ms = ?, fault = ?"
                 " WHERE id = ? AND outcome = 'running'");
    st.AddAll(ToString(FailureReason::kAborted), NowMs(),
              "store write failed: " + commits_.store_fault()->detail(), id_)
        .Run();
  });
}

Status TrialWriter::AppendStep(const TrialStep& step) {
  if (finished_) return Status::Fault("trial " + std::to_string(id_) + " already finished");
  // Batched rows are written later: refuse a repeated index now, as the
  // table's key would when written at once.
  if (batched_ && !batched_indices_.insert(step.index).second) {
    return Status::Fault(StatusCode::kStore, db_.path() + ": trial " + std::to_string(id_) +
                                                 " already has step " + std::to_string(step.index));
  }
  return commits_.Row([this, step] {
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
    if (step.truth && step.truth->horns) {
      AddJoints(insert_, *step.truth->horns);
    } else {
      for (int j = 0; j < kJointCount; ++j) insert_.Add(std::nullopt);
    }
    if (step.frame) {
      const auto rgb = FrameBytes(*step.frame);
      insert_.AddAll(rgb, FrameChecksum(rgb));
    } else {
      insert_.AddAll(std::nullopt, std::nullopt);
    }
    insert_.Run();  // kEveryFrame: autocommit, one WAL commit per step, no fsync
  });
}

Status TrialWriter::Finish(const TrialInfo& final_info) {
  if (finished_) return Status::Fault("trial " + std::to_string(id_) + " already finished");
  if (final_info.outcome == TrialOutcome::kRunning) {
    return Status::Fault("trial " + std::to_string(id_) + " cannot finish as running");
  }
  if (!commits_.store_fault()) {
    try {
      // Steps first: a trial is never scored over steps that then fail to
      // commit.
      commits_.Flush();
      Transaction tx(db_);
      Statement st(db_,
                   "UPDATE trials SET ended_ms = ?, outcome = ?, reason = ?, scorer = ?, fault = ?,"
                   " notes = ?, time_to_centre_s = ?, base_path = ?, max_base_step = ?,"
                   " base_overshoots = ?, final_base = ?, late_ticks = ?, worst_period_ms = ?,"
                   " rule_centre_px = ?, rule_min_visible = ?, rule_settle_ticks = ?,"
                   " rule_settle_rad = ?, rule_settle_on = ?, closure_dx = ?, closure_dy = ?,"
                   " closure_visible = ?, settle_step = ?, settle_joint = ?, settled_on = ?"
                   " WHERE id = ?");
      st.AddAll(final_info.ended_ms, ToString(final_info.outcome), ToString(final_info.reason),
                final_info.scorer, final_info.fault, final_info.notes);
      if (const auto& b = final_info.behaviour) {
        st.AddAll(b->time_to_centre_s, b->base_path_rad, b->max_base_step_rad, b->base_overshoots,
                  b->final_base_rad);
      } else {
        st.AddAll(std::nullopt, std::nullopt, std::nullopt, std::nullopt, std::nullopt);
      }
      st.AddAll(final_info.late_ticks, final_info.worst_period_ms);
      AddTrialJudgement(st, final_info.rule, final_info.judgement);
      st.Add(id_).Run();
      Statement clear(db_, "DELETE FROM trial_closures WHERE trial_id = ?");
      clear.Add(id_).Run();
      InsertClosures(db_, id_, final_info.closures);
      tx.Commit();
      finished_ = true;
      return Status::Ok();
    } catch (const StoreError& e) {
      commits_.Note(e);
      if (!commits_.store_fault()) return Status::Fault(StatusCode::kStore, e.what());
    }
  }
  finished_ = true;
  EndAfterStoreFault();
  return Status::Fault(StatusCode::kStore, commits_.store_fault()->what());
}

}  // namespace bc::db
