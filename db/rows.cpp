#include "db/rows.hpp"

#include <chrono>
#include <cstring>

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

}  // namespace bc::db
