#pragma once
// Thin RAII over the SQLite C API (after SQLiteCpp): a connection, a prepared
// statement, a transaction. sqlite3 is forward-declared so <sqlite3.h> stays
// out of every header. Failures throw StoreError "<file>: <problem>".
//
// Thread-safety: a Connection and everything made from it belong to one
// thread (DESIGN.md: one connection per thread).
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "db/store_error.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace bc::db {

/// How a Connection opens its file.
enum class OpenMode {
  kReadOnly,   ///< SQLITE_OPEN_READONLY: no statement can write
  kImmutable,  ///< read-only, no locks, no -shm: a WAL store in a read-only folder
  kReadWrite,  ///< a missing file is an error and is not created
  kCreate,     ///< read-write, created when missing
};

/// Refuses paths whose writes would not reach a file of that name: "",
/// ":memory:" and URIs ("file:..."). Throws StoreError kBadPath.
void CheckStorePath(const std::string& path);

/// One open database file. Non-copyable, non-movable: statements keep a
/// reference to it, so owners hold it by unique_ptr.
///
/// Busy: a connection waits for another process's lock up to kBusyTimeoutMs,
/// polling with a short, jittered backoff so that several waiting writers all
/// get their turn; only then does a statement fail with StoreProblem::kLocked.
class Connection {
 public:
  static constexpr int kBusyTimeoutMs = 60000;

  /// Opens `path` (CheckStorePath first). Does no I/O on the file beyond
  /// opening it.
  Connection(const std::string& path, OpenMode mode);
  /// kCreate when `create`, else kReadWrite.
  Connection(const std::string& path, bool create)
      : Connection(path, create ? OpenMode::kCreate : OpenMode::kReadWrite) {}
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  const std::string& path() const { return path_; }
  sqlite3* handle() const { return db_; }

  /// Runs one or more statements that take no parameters (DDL, PRAGMAs).
  void Exec(std::string_view sql);
  /// Rowid of the last INSERT on this connection.
  std::int64_t LastInsertId() const;
  /// Rows changed by the last INSERT/UPDATE/DELETE on this connection.
  int Changes() const;
  /// True inside BEGIN ... COMMIT (e.g. a batched writer's open group).
  bool InTransaction() const;
  /// True when SQLite opened the file read-only (mode, or a read-only file).
  bool ReadOnly() const;
  /// Throws StoreError kReadOnly naming what is read-only (file, folder or
  /// file system) when ReadOnly().
  void RequireWritable() const;
  /// How long a statement waits for another process's lock (default
  /// kBusyTimeoutMs) before failing with StoreProblem::kLocked.
  void SetBusyTimeoutMs(int ms) { busy_timeout_ms_ = ms; }
  /// Throws StoreError "<file>: <problem>".
  [[noreturn]] void Fail(std::string_view problem, StoreProblem code = StoreProblem::kOther) const;
  /// Throws StoreError classified from the last failed call's extended
  /// result code and errno, with a one-line message saying what is wrong.
  [[noreturn]] void FailWithSqliteMessage() const;

 private:
  friend class Statement;
  [[noreturn]] void FailWithCode(int extended_code, int sys_errno,
                                 const std::string& sqlite_message) const;
  static int OnBusy(void* self, int attempts);

  std::string path_;
  sqlite3* db_ = nullptr;
  int busy_timeout_ms_ = kBusyTimeoutMs;
  std::int64_t busy_since_ms_ = 0;  // steady clock, start of the current wait
  std::uint32_t busy_jitter_ = 0;   // LCG state spreading the waiters' polls
};

/// A prepared statement. Values go in as bound parameters only; Bind* index
/// from 1 like SQLite, Column* from 0. Non-copyable.
class Statement {
 public:
  Statement(Connection& db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  /// NaN is stored as NULL (SQLite's own rule), read back as NaN by Double().
  void Bind(int index, double v);
  void Bind(int index, std::int64_t v);
  void Bind(int index, int v) { Bind(index, static_cast<std::int64_t>(v)); }
  /// Seeds: the 64 bits are stored as SQLite's signed integer, read back
  /// with Uint64().
  void Bind(int index, std::uint64_t v) { Bind(index, static_cast<std::int64_t>(v)); }
  void Bind(int index, std::string_view text);
  void Bind(int index, const std::string& text) { Bind(index, std::string_view(text)); }
  void Bind(int index, const char* text) { Bind(index, std::string_view(text)); }
  void Bind(int index, std::span<const std::uint8_t> blob);
  void Bind(int index, std::nullopt_t);
  template <typename T>
  void Bind(int index, const std::optional<T>& v) {
    if (v) {
      Bind(index, *v);
    } else {
      Bind(index, std::nullopt);
    }
  }
  /// Binds the next parameter (1, 2, ... after construction or Reset), so
  /// long column lists read in order without hand-counted indices.
  template <typename T>
  Statement& Add(const T& v) {
    Bind(++next_param_, v);
    return *this;
  }
  template <typename... T>
  Statement& AddAll(const T&... v) {
    (Add(v), ...);
    return *this;
  }

  /// Advances; true while a row is available.
  bool Step();
  /// Steps a statement that returns no rows.
  void Run();
  /// Ready to run again with new bindings (Add starts again at 1).
  void Reset();

  bool IsNull(int col) const;
  std::int64_t Int(int col) const;
  std::uint64_t Uint64(int col) const { return static_cast<std::uint64_t>(Int(col)); }
  double Double(int col) const;  ///< NULL reads as NaN
  std::string Text(int col) const;
  /// Valid until the next Step/Reset.
  std::span<const std::uint8_t> Blob(int col) const;
  std::optional<std::int64_t> OptionalInt(int col) const;
  /// Columns of the result, and a column's name (as SELECT gives it).
  int ColumnCount() const;
  std::string ColumnName(int col) const;
  /// Binds parameter `index` to `src`'s column `col` of its current row,
  /// with its type and bytes (copied): rows move between stores unchanged.
  void BindColumn(int index, const Statement& src, int col);

 private:
  Connection& db_;
  sqlite3_stmt* stmt_ = nullptr;
  int next_param_ = 0;
};

/// BEGIN IMMEDIATE ... COMMIT; rolls back in the destructor unless committed.
/// IMMEDIATE takes the write lock up front so a busy writer waits on the
/// busy timeout instead of failing half-way. Inside an open transaction it
/// nests as a savepoint (committed with the outer one).
class Transaction {
 public:
  explicit Transaction(Connection& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void Commit();

 private:
  Connection& db_;
  bool nested_ = false;
  bool done_ = false;
};

}  // namespace bc::db
