#include "db/rows.hpp"

#include <chrono>
#include <cstring>
#include <string>

#include "db/frame_checksum.hpp"

namespace bc::db {

void AddJoints(Statement& st, const Joints& j) {
  for (double v : j) st.Add(v);
}

Joints ReadJoints(const Statement& st, int& col) {
  Joints j{};
  for (double& v : j) v = st.Double(col++);
  return j;
}

std::span<const std::uint8_t> FrameBytes(const Frame& f) { return {f.rgb.data(), f.rgb.size()}; }

bool ReadFrame(std::span<const std::uint8_t> blob, Frame& out) {
  if (blob.size() != out.rgb.size()) return false;
  std::memcpy(out.rgb.data(), blob.data(), blob.size());
  return true;
}

void InsertClosures(Connection& db, std::int64_t trial_id,
                    const std::vector<ClosureEvent>& closures) {
  Statement st(db, "INSERT INTO trial_closures (trial_id, seq, step, t_ms) VALUES (?, ?, ?, ?)");
  for (std::size_t i = 0; i < closures.size(); ++i) {
    st.Reset();
    st.AddAll(trial_id, static_cast<std::int64_t>(i), closures[i].step, closures[i].t_ms).Run();
  }
}

std::int64_t NowMs() {
  using namespace std::chrono;
  return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}

void AddTrialJudgement(Statement& st, const std::optional<SuccessRule>& rule,
                       const std::optional<ClosureJudgement>& judgement) {
  if (rule) {
    st.AddAll(rule->centre_tolerance_px, rule->min_visible, rule->settle_ticks,
              rule->settle_step_rad, std::string(ToString(rule->settle_on)));
  } else {
    st.AddAll(std::nullopt, std::nullopt, std::nullopt, std::nullopt, std::nullopt);
  }
  if (judgement) {
    const ClosureJudgement& j = *judgement;
    st.AddAll(j.dx_px, j.dy_px, j.visible, j.settle_step_rad, j.settle_joint,
              std::string(ToString(j.settled_on)));
  } else {
    st.AddAll(std::nullopt, std::nullopt, std::nullopt, std::nullopt, std::nullopt, std::nullopt);
  }
}

namespace {
std::optional<double> OptionalDouble(const Statement& st, int col) {
  return st.IsNull(col) ? std::nullopt : std::optional<double>(st.Double(col));
}
SettleOn ReadSettleOn(const Connection& db, const Statement& st, int col) {
  const std::optional<SettleOn> on = ParseSettleOn(st.Text(col));
  if (!on) db.Fail("trial settle angles '" + st.Text(col) + "' are neither horns nor commands");
  return *on;
}
}  // namespace

void ReadTrialJudgement(const Connection& db, const Statement& st, int& col, TrialInfo& t) {
  const int c = col;
  col += 11;
  if (!st.IsNull(c)) {
    SuccessRule r;
    r.centre_tolerance_px = st.Double(c);
    r.min_visible = st.Double(c + 1);
    r.settle_ticks = static_cast<int>(st.Int(c + 2));
    r.settle_step_rad = st.Double(c + 3);
    r.settle_on = ReadSettleOn(db, st, c + 4);
    t.rule = r;
  }
  // Stored for every trial that ran to a closure, with settled_on always
  // set (each measurement may be NULL).
  if (st.IsNull(c + 10)) return;
  ClosureJudgement j;
  j.dx_px = OptionalDouble(st, c + 5);
  j.dy_px = OptionalDouble(st, c + 6);
  j.visible = OptionalDouble(st, c + 7);
  j.settle_step_rad = OptionalDouble(st, c + 8);
  if (!st.IsNull(c + 9)) j.settle_joint = static_cast<int>(st.Int(c + 9));
  j.settled_on = ReadSettleOn(db, st, c + 10);
  t.judgement = j;
}

std::vector<TrialStep> ReadTrialSteps(Connection& db, std::int64_t trial_id, bool with_frames) {
  Statement st(db,
               std::string("SELECT idx, t_ms, j0, j1, j2, j3, j4, j5, c0, c1, c2, c3, c4, c5,"
                           " has_truth, centre_x, centre_y, visible, h0, h1, h2, h3, h4, h5, ") +
                   (with_frames ? "frame, frame_xxh64" : "NULL, NULL") +
                   " FROM trial_steps WHERE trial_id = ? ORDER BY idx");
  st.Add(trial_id);
  std::vector<TrialStep> out;
  while (st.Step()) {
    TrialStep& s = out.emplace_back();
    int c = 0;
    s.index = static_cast<int>(st.Int(c++));
    s.t_ms = st.Int(c++);
    s.joints = ReadJoints(st, c);
    s.command = ReadJoints(st, c);
    if (st.Int(c++) != 0) {
      s.truth = GroundTruth{st.Double(c), st.Double(c + 1), st.Double(c + 2), std::nullopt};
      int h = c + 3;
      if (!st.IsNull(h)) s.truth->horns = ReadJoints(st, h);
    }
    c += 9;
    const std::string where =
        "trial " + std::to_string(trial_id) + " step " + std::to_string(s.index);
    if (!st.IsNull(c) && !ReadFrame(st.Blob(c), s.frame.emplace())) {
      db.Fail(where + ": image blob has the wrong size");
    }
    if (!st.IsNull(c) && !st.IsNull(c + 1) && FrameChecksum(st.Blob(c)) != st.Uint64(c + 1)) {
      db.Fail(where + ": checksum mismatch");
    }
  }
  return out;
}

}  // namespace bc::db
