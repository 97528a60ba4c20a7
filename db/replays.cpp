// Replays of stored demos (schema 9): the replay, linked to its demo, and
// every tick it ran, committed one by one.
#include <unistd.h>

#include "db/rows.hpp"
#include "db/store.hpp"

namespace bc::db {
namespace {

constexpr const char* kReplayColumns =
    "id, demo_id, driver, clock, started_ms, ended_ms, status, frame_count, fault, late_ticks,"
    " worst_period_ms, seed, config, report, writer_pid";

ReplayInfo ReadReplay(const Statement& st) {
  ReplayInfo r;
  int c = 0;
  r.id = st.Int(c++);
  r.demo_id = st.Int(c++);
  r.driver = st.Text(c++);
  r.clock = st.Text(c++);
  r.started_ms = st.Int(c++);
  r.ended_ms = st.OptionalInt(c++).value_or(0);
  r.status = st.Text(c++);
  r.frame_count = static_cast<int>(st.Int(c++));
  r.fault = st.Text(c++);
  if (const auto late = st.OptionalInt(c++)) r.late_ticks = static_cast<int>(*late);
  if (!st.IsNull(c)) r.worst_period_ms = st.Double(c);
  ++c;
  r.seed = st.Uint64(c++);
  r.config = st.Text(c++);
  r.report = st.Text(c++);
  r.writer_pid = st.Int(c++);
  return r;
}

}  // namespace

std::int64_t Store::BeginReplay(const ReplayInfo& info) {
  GetDemo(info.demo_id);  // "no demo 12"
  Statement st(*db_,
               "INSERT INTO replays (demo_id, driver, clock, started_ms, status, seed, config,"
               " writer_pid) VALUES (?, ?, ?, ?, 'running', ?, ?, ?)");
  st.AddAll(info.demo_id, info.driver, info.clock, info.started_ms ? info.started_ms : NowMs(),
            info.seed, info.config, static_cast<std::int64_t>(getpid()))
      .Run();
  return db_->LastInsertId();
}

void Store::AppendReplayTick(std::int64_t replay_id, const ReplayTick& tick) {
  Statement st(*db_,
               "INSERT INTO replay_frames (replay_id, idx, t_ms, j0, j1, j2, j3, j4, j5, c0, c1,"
               " c2, c3, c4, c5, rgb) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  st.AddAll(replay_id, tick.index, tick.t_ms);
  for (double v : tick.read) st.Add(v);
  for (double v : tick.command) st.Add(v);
  st.Add(std::span<const std::uint8_t>(tick.frame.rgb.data(), tick.frame.rgb.size())).Run();
}

void Store::FinishReplay(const ReplayInfo& info) {
  Statement st(*db_,
               "UPDATE replays SET ended_ms = ?, status = ?, frame_count = ?, fault = ?,"
               " late_ticks = ?, worst_period_ms = ?, report = ? WHERE id = ?");
  st.AddAll(info.ended_ms ? info.ended_ms : NowMs(), info.status, info.frame_count, info.fault,
            info.late_ticks, info.worst_period_ms, info.report, info.id)
      .Run();
  if (db_->Changes() == 0) db_->Fail("no replay " + std::to_string(info.id));
}

ReplayInfo Store::GetReplay(std::int64_t id) const {
  Statement st(*db_, std::string("SELECT ") + kReplayColumns + " FROM replays WHERE id = ?");
  st.Add(id);
  if (!st.Step()) db_->Fail("no replay " + std::to_string(id));
  return ReadReplay(st);
}

std::vector<ReplayInfo> Store::ListReplays(std::optional<std::int64_t> demo_id) const {
  Statement st(*db_, std::string("SELECT ") + kReplayColumns +
                         " FROM replays WHERE ?1 IS NULL OR demo_id = ?1 ORDER BY id");
  st.Add(demo_id);
  std::vector<ReplayInfo> out;
  while (st.Step()) out.push_back(ReadReplay(st));
  return out;
}

std::vector<ReplayTick> Store::LoadReplayTicks(std::int64_t replay_id) const {
  Statement st(*db_,
               "SELECT idx, t_ms, j0, j1, j2, j3, j4, j5, c0, c1, c2, c3, c4, c5, rgb FROM"
               " replay_frames WHERE replay_id = ? ORDER BY idx");
  st.Add(replay_id);
  std::vector<ReplayTick> out;
  while (st.Step()) {
    ReplayTick& t = out.emplace_back();
    int c = 0;
    t.index = static_cast<int>(st.Int(c++));
    t.t_ms = st.Int(c++);
    t.read = ReadJoints(st, c);
    t.command = ReadJoints(st, c);
    if (!ReadFrame(st.Blob(c), t.frame)) {
      db_->Fail("replay " + std::to_string(replay_id) + " tick " + std::to_string(t.index) +
                ": image blob has the wrong size");
    }
  }
  return out;
}

}  // namespace bc::db
