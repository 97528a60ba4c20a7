#pragma once
// Column helpers shared by the store and its writers: joint arrays as six
// REAL columns, frames as 12,288-byte blobs, closures, the wall clock.
#include <cstdint>
#include <optional>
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

/// Binds a trial's rule and judgement as the trials columns rule_centre_px,
/// rule_min_visible, rule_settle_ticks, rule_settle_rad, rule_settle_on,
/// closure_dx, closure_dy, closure_visible, settle_step, settle_joint,
/// settled_on (schema 8), in that order, NULL where absent.
void AddTrialJudgement(Statement& st, const std::optional<SuccessRule>& rule,
                       const std::optional<ClosureJudgement>& judgement);
/// Reads them starting at `col`, advancing it past all eleven.
void ReadTrialJudgement(const Connection& db, const Statement& st, int& col, TrialInfo& t);

/// A trial's steps in order, frames checked against their checksums, or
/// without their frames (not even read) when !with_frames.
std::vector<TrialStep> ReadTrialSteps(Connection& db, std::int64_t trial_id, bool with_frames);

}  // namespace bc::db
