#pragma once
// Column helpers shared by the store and its writers: joint arrays as six
// REAL columns, frames as 12,288-byte blobs, closures, the wall clock.
#include <cstdint>
#include <span>
#include <vector>

#include "db/sqlite.hpp"
#include "engine/records.hpp"

namespace bc::db {

/// Binds six joint values as the next six parameters.
void AddJoints(Statement& st, const Joints& j);
/// Reads six joint columns starting at `col`, advancing it.
Joints ReadJoints(const Statement& st, int& col);
/// The frame as blob bytes.
std::span<const std::uint8_t> FrameBytes(const Frame& f);
/// Copies a blob into a frame; false when it is not kFrameBytes long.
bool ReadFrame(std::span<const std::uint8_t> blob, Frame& out);
/// Inserts a trial's closure events in order (caller holds the transaction).
void InsertClosures(Connection& db, std::int64_t trial_id,
                    const std::vector<ClosureEvent>& closures);
/// Unix epoch milliseconds.
std::int64_t NowMs();

}  // namespace bc::db
