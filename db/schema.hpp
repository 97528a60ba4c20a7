#pragma once
// The store's schema and its migrations, keyed by PRAGMA user_version.
#include "db/sqlite.hpp"

namespace bc::db {

/// The newest schema this code knows. A file with a higher user_version was
/// written by a newer bcstation and is refused untouched.
inline constexpr int kSchemaVersion = 9;

/// Marks the file as a bcstation store (PRAGMA application_id, "bcst").
inline constexpr int kApplicationId = 0x62637374;

/// What the opener of a store will do with it.
enum class StoreAccess {
  kRead,   ///< never writes: nothing is created, set or migrated
  kWrite,  ///< may initialise an empty file and migrate an older schema
};

/// Prepares a freshly opened connection: refuses files that are not SQLite,
/// belong to another application or come from a newer schema (all before
/// anything is written). For kWrite it then sets WAL, synchronous=NORMAL and
/// foreign keys and applies missing migrations, each with its user_version
/// bump in one transaction. For kRead it also refuses a file that is not
/// already a bcstation store (e.g. zero bytes: "not a bcstation store (empty
/// file)") and an older schema (kOlderSchema), and writes nothing. Throws
/// StoreError "<file>: <problem>" with its StoreProblem.
void PrepareStore(Connection& db, StoreAccess access = StoreAccess::kWrite);

/// The SQL of migration `version` (1..kSchemaVersion), e.g. for a test that
/// builds a store of an older schema. Throws std::out_of_range otherwise.
const char* MigrationSql(int version);

}  // namespace bc::db
