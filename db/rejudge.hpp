#pragma once
// Schema 8's migration step (db/schema.cpp): the stored trials' closures
// measured again by the success rule's own code.
#include "db/sqlite.hpp"

namespace bc::db {

/// For every trial that ran to its end with a closure: scores its stored
/// steps again with the rule it was scored by (before schema 8: the default
/// tolerances on the commanded angles; the operator's own answer for an
/// operator-scored trial), stores what the rule measured at the first
/// closure, and splits the old reason early_closure into not_centred or
/// not_settled. Never changes an outcome: where the steps score otherwise
/// than stored (db check reports it), only the measurements are written.
/// The caller holds the migration's transaction.
void RejudgeStoredTrials(Connection& db);

}  // namespace bc::db
