#include "db/sqlite.hpp"

#include <sqlite3.h>

#include <cmath>
#include <limits>

namespace bc::db {
namespace {
constexpr int kBusyTimeoutMs = 5000;  // a second writer waits this long for the lock
}  // namespace

Connection::Connection(const std::string& path, bool create) : path_(path) {
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX | (create ? SQLITE_OPEN_CREATE : 0);
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close_v2(db_);
    db_ = nullptr;
    Fail(message);
  }
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, kBusyTimeoutMs);
}

Connection::~Connection() {
  // close_v2 defers the close until every statement is finalised, so the
  // destruction order of owners cannot leak the handle.
  sqlite3_close_v2(db_);
}

void Connection::Exec(std::string_view sql) {
  const std::string text(sql);
  char* error = nullptr;
  if (sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error ? error : sqlite3_errmsg(db_);
    sqlite3_free(error);
    Fail(message);
  }
}

std::int64_t Connection::LastInsertId() const { return sqlite3_last_insert_rowid(db_); }

int Connection::Changes() const { return sqlite3_changes(db_); }

bool Connection::InTransaction() const { return sqlite3_get_autocommit(db_) == 0; }

void Connection::Fail(std::string_view problem) const {
  throw StoreError(path_ + ": " + std::string(problem));
}

void Connection::FailWithSqliteMessage() const { Fail(sqlite3_errmsg(db_)); }

Statement::Statement(Connection& db, std::string_view sql) : db_(db) {
  if (sqlite3_prepare_v2(db.handle(), sql.data(), static_cast<int>(sql.size()), &stmt_, nullptr) !=
      SQLITE_OK) {
    db_.FailWithSqliteMessage();
  }
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

void Statement::Bind(int index, double v) {
  const int rc =
      std::isnan(v) ? sqlite3_bind_null(stmt_, index) : sqlite3_bind_double(stmt_, index, v);
  if (rc != SQLITE_OK) db_.FailWithSqliteMessage();
}

void Statement::Bind(int index, std::int64_t v) {
  if (sqlite3_bind_int64(stmt_, index, v) != SQLITE_OK) db_.FailWithSqliteMessage();
}

void Statement::Bind(int index, std::string_view text) {
  if (sqlite3_bind_text64(stmt_, index, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8) !=
      SQLITE_OK) {
    db_.FailWithSqliteMessage();
  }
}

void Statement::Bind(int index, std::span<const std::uint8_t> blob) {
  // A zero-length blob must stay a blob, not NULL: pass a valid pointer.
  static constexpr std::uint8_t kEmpty = 0;
  const void* data = blob.empty() ? &kEmpty : blob.data();
  if (sqlite3_bind_blob64(stmt_, index, data, blob.size(), SQLITE_TRANSIENT) != SQLITE_OK) {
    db_.FailWithSqliteMessage();
  }
}

void Statement::Bind(int index, std::nullopt_t) {
  if (sqlite3_bind_null(stmt_, index) != SQLITE_OK) db_.FailWithSqliteMessage();
}

bool Statement::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  // Reset so the statement is reusable after, e.g., a constraint failure.
  const std::string message = sqlite3_errmsg(db_.handle());
  sqlite3_reset(stmt_);
  db_.Fail(message);
}

void Statement::Run() {
  while (Step()) {
  }
}

void Statement::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  next_param_ = 0;
}

bool Statement::IsNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

std::int64_t Statement::Int(int col) const { return sqlite3_column_int64(stmt_, col); }

double Statement::Double(int col) const {
  if (IsNull(col)) return std::numeric_limits<double>::quiet_NaN();
  return sqlite3_column_double(stmt_, col);
}

std::string Statement::Text(int col) const {
  const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
  const int size = sqlite3_column_bytes(stmt_, col);
  return text ? std::string(text, static_cast<std::size_t>(size)) : std::string();
}

std::span<const std::uint8_t> Statement::Blob(int col) const {
  const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, col));
  const int size = sqlite3_column_bytes(stmt_, col);
  if (!data) return {};
  return {data, static_cast<std::size_t>(size)};
}

std::optional<std::int64_t> Statement::OptionalInt(int col) const {
  if (IsNull(col)) return std::nullopt;
  return Int(col);
}

Transaction::Transaction(Connection& db) : db_(db), nested_(db.InTransaction()) {
  db_.Exec(nested_ ? "SAVEPOINT bc_tx" : "BEGIN IMMEDIATE");
}

Transaction::~Transaction() {
  if (done_) return;
  sqlite3_exec(db_.handle(), nested_ ? "ROLLBACK TO bc_tx; RELEASE bc_tx" : "ROLLBACK", nullptr,
               nullptr, nullptr);
}

void Transaction::Commit() {
  db_.Exec(nested_ ? "RELEASE bc_tx" : "COMMIT");
  done_ = true;
}

}  // namespace bc::db
