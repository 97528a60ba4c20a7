#include "db/demo_writer.hpp"

#include <algorithm>

#include "db/demo_fingerprint.hpp"
#include "db/frame_checksum.hpp"
#include "db/rows.hpp"

namespace bc::db {

DemoWriter::DemoWriter(Connection& db, std::int64_t id, FlushPolicy policy)
    : db_(db),
      id_(id),
      insert_(db,
              "INSERT INTO frames (demo_id, idx, t_ms, j0, j1, j2, j3, j4, j5,"
              " v0, v1, v2, v3, v4, v5, buttons, rgb, rgb_xxh64)"
              " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"),
      commits_(db, policy),
      batched_(policy == FlushPolicy::kBatched) {}

DemoWriter::~DemoWriter() {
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
                 "UPDATE demos SET status = 'cut_short', ended_ms = ?, fault = ?"
                 " WHERE id = ? AND status = 'recording'");
    st.AddAll(NowMs(), "recording ended without Finish", id_).Run();
  } catch (const StoreError&) {
    // The row stays `recording`; db check reports it once this process ends.
  }
}

int DemoWriter::StoredFrames() {
  Statement st(db_, "SELECT count(*) FROM frames WHERE demo_id = ?");
  st.Add(id_);
  return st.Step() ? static_cast<int>(st.Int(0)) : 0;
}

void DemoWriter::Remove() {
  Statement st(db_, "DELETE FROM demos WHERE id = ? AND status = 'recording'");
  st.Add(id_).Run();
}

void DemoWriter::EndAfterStoreFault() noexcept {
  // Best effort on a store that just failed: the cause once, on this demo;
  // a demo that lost every frame is removed. If even this fails the row
  // stays `recording` and db check reports it once this process ends.
  commits_.LastWord([&] {
    if (StoredFrames() == 0) {
      Remove();
      return;
    }
    Statement st(db_,
                 "UPDATE demos SET status = 'cut_short', ended_ms = ?, fault = ?"
                 " WHERE id = ? AND status = 'recording'");
    st.AddAll(NowMs(), "store write failed: " + commits_.store_fault()->detail(), id_).Run();
  });
}

Status DemoWriter::Append(const FrameRecord& frame) {
  if (finished_) return Status::Fault("demo " + std::to_string(id_) + " already finished");
  // Batched rows are written later: refuse a repeated index now, as the
  // table's key would when written at once.
  if (batched_ && !batched_indices_.insert(frame.index).second) {
    return Status::Fault(StatusCode::kStore, db_.path() + ": demo " + std::to_string(id_) +
                                                 " already has frame " +
                                                 std::to_string(frame.index));
  }
  const std::uint64_t checksum = FrameChecksum(FrameBytes(frame.frame));
  Status st = commits_.Row([this, frame, checksum] {
    insert_.Reset();
    insert_.AddAll(id_, frame.index, frame.t_ms);
    AddJoints(insert_, frame.joints);
    AddJoints(insert_, frame.command.velocity);
    insert_.AddAll(static_cast<std::int64_t>(frame.command.buttons), FrameBytes(frame.frame),
                   checksum);
    insert_.Run();  // kEveryFrame: autocommit, one WAL commit per frame, no fsync
  });
  if (st) prints_.push_back({frame.index, {checksum, frame.joints}});
  return st;
}

Status DemoWriter::Finish(const DemoInfo& final_info) {
  if (finished_) return Status::Fault("demo " + std::to_string(id_) + " already finished");
  if (final_info.status == DemoStatus::kRecording) {
    return Status::Fault("demo " + std::to_string(id_) + " cannot finish as recording");
  }
  if (!commits_.store_fault()) {
    try {
      // Frames first: a demo is never marked finished over frames that
      // then fail to commit.
      commits_.Flush();
      std::sort(prints_.begin(), prints_.end(),
                [](const auto& a, const auto& b) { return a.first < b.first; });
      DemoFingerprint print;
      for (const auto& [index, p] : prints_) print.Add(p.first, p.second);
      std::optional<std::uint64_t> fingerprint;
      if (!print.empty()) fingerprint = print.Value();
      Statement st(db_,
                   "UPDATE demos SET status = ?, ended_ms = ?, achieved_hz = ?, late_ticks = ?,"
                   " worst_period_ms = ?, fault = ?, notes = ?, fingerprint = ? WHERE id = ?");
      st.AddAll(ToString(final_info.status), final_info.ended_ms, final_info.achieved_hz,
                final_info.late_ticks, final_info.worst_period_ms, final_info.fault,
                final_info.notes, fingerprint, id_)
          .Run();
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
