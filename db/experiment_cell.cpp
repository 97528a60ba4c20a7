#include "db/experiment_cell.hpp"

#include <unistd.h>

#include <array>

#include "db/store.hpp"

namespace bc::db {

std::string_view ToString(CellStatus s) {
  switch (s) {
    case CellStatus::kPending:
      return "pending";
    case CellStatus::kClaimed:
      return "claimed";
    case CellStatus::kDone:
      return "done";
  }
  return "pending";
}

std::optional<CellStatus> ParseCellStatus(std::string_view s) {
  for (CellStatus c : {CellStatus::kPending, CellStatus::kClaimed, CellStatus::kDone}) {
    if (ToString(c) == s) return c;
  }
  return std::nullopt;
}

std::string HostName() {
  std::array<char, 256> buf{};
  if (gethostname(buf.data(), buf.size() - 1) != 0) return "localhost";
  return buf.data();
}

bool ClaimStale(const ExperimentCell& c, const std::string& host, std::int64_t now_ms) {
  if (now_ms - c.heartbeat_ms > kClaimStaleMs) return true;
  return c.holder_host == host && !WriterAlive(c.holder_pid);
}

}  // namespace bc::db
