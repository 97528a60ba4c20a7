#pragma once
// The one exception type of the store: setup, I/O and SQL failures, with a
// code saying what kind of failure it is so callers decide on the code, never
// on the message.
#include <stdexcept>
#include <string>

namespace bc::db {

/// What went wrong, mapped in one place (db/sqlite.cpp) from SQLite's
/// extended result codes and errno.
enum class StoreProblem {
  kOther,        ///< a statement failed (constraint, misuse, unknown stored value)
  kBadPath,      ///< "", ":memory:" or a URI: writes would not reach the named file
  kMissing,      ///< no file at the path
  kNotStore,     ///< empty, a folder, another application's SQLite file, no schema
  kNotSqlite,    ///< not an SQLite file at all (or its header is destroyed)
  kNewerSchema,  ///< written by a newer bcstation
  kOlderSchema,  ///< needs a migration, which a read-only open must not do
  kPermission,   ///< the file or its folder may not be opened by this user
  kReadOnly,     ///< readable but not writable: file, folder or file system
  kLocked,       ///< another process held the lock past the busy timeout
  kCorrupt,      ///< damaged pages: `bcstation db check` says where
  kFull,         ///< the disk (or the store's page limit) is full
  kIo,           ///< any other I/O error
};

/// A store failure. what() is one line, "<file>: <problem>", fit to print
/// after "bcstation: "; detail() is the part after "<file>: ".
class StoreError : public std::runtime_error {
 public:
  explicit StoreError(const std::string& what, StoreProblem problem = StoreProblem::kOther)
      : std::runtime_error(what), problem_(problem) {}
  StoreError(const std::string& file, const std::string& detail, StoreProblem problem)
      : std::runtime_error(file + ": " + detail), problem_(problem), detail_(detail) {}

  StoreProblem problem() const noexcept { return problem_; }
  std::string detail() const { return detail_.empty() ? std::string(what()) : detail_; }
  /// The store itself failed (damaged, full, read-only, locked, unreadable),
  /// as opposed to one statement being refused: a writer must stop.
  bool IsStoreFault() const noexcept {
    switch (problem_) {
      case StoreProblem::kOther:
      case StoreProblem::kBadPath:
      case StoreProblem::kMissing:
      case StoreProblem::kNotStore:
      case StoreProblem::kNewerSchema:
      case StoreProblem::kOlderSchema:
        return false;
      default:
        return true;
    }
  }

 private:
  StoreProblem problem_;
  std::string detail_;
};

}  // namespace bc::db
