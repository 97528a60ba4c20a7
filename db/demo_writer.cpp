#include "db/demo_writer.hpp"

#include "db/rows.hpp"

namespace bc::db {

DemoWriter::DemoWriter(Connection& db, std::int64_t id, FlushPolicy policy)
    : db_(db),
      id_(id),
      insert_(db,
              "INSERT INTO frames (demo_id, idx, t_ms, j0, j1, j2, j3, j4, j5,"
              " v0, v1, v2, v3, v4, v5, buttons, rgb)"
              " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"),
      commits_(db, policy) {}

DemoWriter::~DemoWriter() {
  if (finished_) return;
  try {
    commits_.Flush();
    Statement st(db_,
                 "UPDATE demos SET status = 'cut_short', ended_ms = ?, fault = ?"
                 " WHERE id = ? AND status = 'recording'");
    st.AddAll(NowMs(), "recording ended without Finish", id_).Run();
  } catch (const StoreError&) {
    // The row stays `recording`; db check reports it once this process ends.
  }
}

Status DemoWriter::Append(const FrameRecord& frame) {
  if (finished_) return Status::Fault("demo " + std::to_string(id_) + " already finished");
  return commits_.Row([&] {
    insert_.Reset();
    insert_.AddAll(id_, frame.index, frame.t_ms);
    AddJoints(insert_, frame.joints);
    AddJoints(insert_, frame.command.velocity);
    insert_.AddAll(static_cast<std::int64_t>(frame.command.buttons), FrameBytes(frame.frame));
    insert_.Run();  // kEveryFrame: autocommit, one WAL commit per frame, no fsync
  });
}

Status DemoWriter::Finish(const DemoInfo& final_info) {
  if (finished_) return Status::Fault("demo " + std::to_string(id_) + " already finished");
  if (final_info.status == DemoStatus::kRecording) {
    return Status::Fault("demo " + std::to_string(id_) + " cannot finish as recording");
  }
  try {
    Statement st(db_,
                 "UPDATE demos SET status = ?, ended_ms = ?, achieved_hz = ?, late_ticks = ?,"
                 " fault = ?, notes = ? WHERE id = ?");
    st.AddAll(ToString(final_info.status), final_info.ended_ms, final_info.achieved_hz,
              final_info.late_ticks, final_info.fault, final_info.notes, id_)
        .Run();
    commits_.Flush();
  } catch (const StoreError& e) {
    return Status::Fault(e.what());
  }
  finished_ = true;
  return Status::Ok();
}

}  // namespace bc::db
