// A small SQLite wrapper: a connection in WAL mode with a busy timeout, prepared statements with
// typed binds and columns, transactions. Errors are absl::Status naming the statement.
#ifndef LOSAE_COMMON_SQLITE_DATABASE_H_
#define LOSAE_COMMON_SQLITE_DATABASE_H_

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

struct sqlite3;
struct sqlite3_stmt;

namespace losae::sqlite {

class Statement {
 public:
  Statement(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  ~Statement();

  Statement& Bind(int index, absl::string_view text);
  Statement& BindBlob(int index, absl::string_view bytes);
  Statement& Bind(int index, int64_t value);
  Statement& Bind(int index, double value);
  // True while there is a row; errors end the iteration and are in status().
  bool Step();
  // Runs to completion.
  absl::Status Run();
  absl::Status status() const { return status_; }

  std::string Text(int column) const;
  int64_t Int(int column) const;
  double Double(int column) const;
  bool IsNull(int column) const;

 private:
  friend class Database;
  Statement(sqlite3* db, sqlite3_stmt* stmt, std::string sql)
      : db_(db), stmt_(stmt), sql_(std::move(sql)) {}
  sqlite3* db_;
  sqlite3_stmt* stmt_;
  std::string sql_;
  absl::Status status_;
};

class Database {
 public:
  // Creates the file (and runs `schema`, idempotent SQL) when needed; ":memory:" for tests.
  static absl::StatusOr<std::unique_ptr<Database>> Open(const std::string& path,
                                                        absl::string_view schema);
  ~Database();

  absl::StatusOr<Statement> Prepare(absl::string_view sql);
  absl::Status Exec(absl::string_view sql);
  // A migration: adds `column` (its `definition`, e.g. "INTEGER NOT NULL DEFAULT 0") to a table
  // written before it had one; nothing when it has.
  absl::Status AddColumnIfMissing(absl::string_view table, absl::string_view column,
                                  absl::string_view definition);
  int64_t LastInsertId() const;
  int Changes() const;
  // Callers serialise their use of the connection with this.
  std::mutex& mutex() { return mu_; }

 private:
  explicit Database(sqlite3* db) : db_(db) {}
  sqlite3* db_;
  std::mutex mu_;
};

}  // namespace losae::sqlite

#endif  // LOSAE_COMMON_SQLITE_DATABASE_H_
