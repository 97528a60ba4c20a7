#pragma once
// One cell of an experiment's sweep: a (demo count, representation, seed)
// that gets exactly one model and its trials. Cells are created with their
// experiment; a run claims a cell before working on it (db/cell_claim.hpp),
// so concurrent runs share the cells and never train one twice.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "engine/records.hpp"

namespace bc::db {

/// pending: nobody works on it; claimed: a run holds it; done: its model and
/// trials are stored.
enum class CellStatus { kPending, kClaimed, kDone };
std::string_view ToString(CellStatus s);
std::optional<CellStatus> ParseCellStatus(std::string_view s);

/// A holder renews its claim at least this often while it works.
inline constexpr std::int64_t kClaimHeartbeatMs = 15'000;
/// A claim whose heartbeat is older than this is stale whoever holds it
/// (another host's process cannot be asked whether it lives; a reused pid on
/// this host would otherwise keep a dead claim alive).
inline constexpr std::int64_t kClaimStaleMs = 5 * 60'000;

struct ExperimentCell {
  std::int64_t id = 0;  ///< row id
  std::int64_t experiment_id = 0;
  int number = 0;  ///< 1-based position in the sweep (seed, count, rep order)
  int demo_count = 0;
  ActionRep rep = ActionRep::kDelta;
  std::uint64_t seed = 0;  ///< model seed
  CellStatus status = CellStatus::kPending;
  /// The claim's holder (last holder once done): process id, host name,
  /// Unix ms claimed and last renewed.
  std::int64_t holder_pid = 0;
  std::string holder_host;
  std::int64_t claimed_ms = 0, heartbeat_ms = 0;
  std::optional<std::int64_t> model_id;  ///< set when the cell's model is stored
  /// Where a cell merged from a shard came from (JSON: shard path and uuid,
  /// the shard's model id, merge time); empty for one worked on in place.
  std::string source;
};

/// This machine's host name (claims from other hosts are judged by their
/// heartbeat alone).
std::string HostName();

/// True when a claimed cell's holder can be presumed gone at `now_ms`: its
/// heartbeat is older than kClaimStaleMs, or it was claimed on `host` by a
/// process that no longer exists.
bool ClaimStale(const ExperimentCell& c, const std::string& host, std::int64_t now_ms);

}  // namespace bc::db
