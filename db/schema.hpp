#pragma once
// The store's schema and its migrations, keyed by PRAGMA user_version.
#include "db/sqlite.hpp"

namespace bc::db {

/// The newest schema this code knows. A file with a higher user_version was
/// written by a newer bcstation and is refused untouched.
inline constexpr int kSchemaVersion = 1;

/// Marks the file as a bcstation store (PRAGMA application_id, "bcst").
inline constexpr int kApplicationId = 0x62637374;

/// Prepares a freshly opened connection: refuses files that are not SQLite,
/// belong to another application or come from a newer schema (all before
/// anything is written), then sets WAL, synchronous=NORMAL and foreign keys
/// and applies missing migrations, each with its user_version bump in one
/// transaction. Throws StoreError "<file>: <problem>".
void PrepareStore(Connection& db);

}  // namespace bc::db
