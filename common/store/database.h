// The orchestrator's storage engines behind one interface: SQLite (a file beside one robot, the
// default) and PostgreSQL (a server several robots' orchestrators share). Statements are written
// once, in the SQL both engines accept, with SQLite's `?` / `?N` parameters (the PostgreSQL
// engine sends them as `$N`); the few types the engines spell differently are written as tokens
// that `Database::Dialect` replaces: {ID} (an auto-increment primary key), {INT} (64-bit),
// {REAL} (a double), {BLOB} (bytes) and {ROWID} (PostgreSQL's stand-in for SQLite's implicit
// rowid column, so that `rowid` means the same in both). Errors are absl::Status naming the
// statement; a database that cannot be reached is UNAVAILABLE and is reconnected to with a
// backoff on a later call.
#ifndef LOSAE_COMMON_STORE_DATABASE_H_
#define LOSAE_COMMON_STORE_DATABASE_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace losae::store {

enum class Engine { kSqlite, kPostgresql };
const char* EngineName(Engine engine);

class Statement {
 public:
  // What an engine implements; Statement is the handle callers keep by value.
  class Impl {
   public:
    virtual ~Impl() = default;
    virtual void BindText(int index, absl::string_view text) = 0;
    virtual void BindBlob(int index, absl::string_view bytes) = 0;
    virtual void BindInt(int index, int64_t value) = 0;
    virtual void BindDouble(int index, double value) = 0;
    virtual bool Step() = 0;
    virtual absl::Status status() const = 0;
    virtual std::string Text(int column) const = 0;
    virtual int64_t Int(int column) const = 0;
    virtual double Double(int column) const = 0;
    virtual bool IsNull(int column) const = 0;
    virtual int64_t Changes() const = 0;
  };

  explicit Statement(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
  Statement(Statement&& other) noexcept = default;
  Statement(const Statement&) = delete;
  ~Statement() = default;

  // Parameters count from 1; binding after the first Step has no effect.
  Statement& Bind(int index, absl::string_view text) {
    impl_->BindText(index, text);
    return *this;
  }
  Statement& BindBlob(int index, absl::string_view bytes) {
    impl_->BindBlob(index, bytes);
    return *this;
  }
  Statement& Bind(int index, int64_t value) {
    impl_->BindInt(index, value);
    return *this;
  }
  Statement& Bind(int index, double value) {
    impl_->BindDouble(index, value);
    return *this;
  }
  // True while there is a row; errors end the iteration and are in status().
  bool Step() { return impl_->Step(); }
  // Runs to completion.
  absl::Status Run() {
    while (Step()) {
    }
    return status();
  }
  absl::Status status() const { return impl_->status(); }

  // A text or blob column (bytes as stored).
  std::string Text(int column) const { return impl_->Text(column); }
  int64_t Int(int column) const { return impl_->Int(column); }
  double Double(int column) const { return impl_->Double(column); }
  bool IsNull(int column) const { return impl_->IsNull(column); }
  // Rows the statement inserted, updated or deleted, once it ran.
  int64_t Changes() const { return impl_->Changes(); }

 private:
  std::unique_ptr<Impl> impl_;
};

class Database;

// One step of a component's schema. Steps run in version order, each pending one once, inside
// one write transaction with the record of it (two processes opening one database at once
// migrate it once).
struct Migration {
  int version = 0;
  std::string description;
  std::function<absl::Status(Database&)> apply;
};

class Database {
 public:
  virtual ~Database() = default;

  virtual Engine engine() const = 0;
  // Where the data is, for messages and logs: a path, or user@host:port/dbname (never a
  // password).
  virtual std::string Describe() const = 0;
  // Whether other processes write it too, so that what this process read may have changed
  // without it writing (a read cache must then not be kept).
  virtual bool SharedWithOtherProcesses() const = 0;

  virtual absl::StatusOr<Statement> Prepare(absl::string_view sql) = 0;
  // One or more statements without parameters.
  virtual absl::Status Exec(absl::string_view sql) = 0;

  // A write transaction, exclusive against every other writer of the database, in this
  // process or another (SQLite's BEGIN IMMEDIATE; PostgreSQL's transaction-scoped advisory
  // lock): what it reads stays true until it commits. A connection lost inside one fails every
  // statement until Rollback (nothing after the loss is written outside it).
  virtual absl::Status Begin() = 0;
  virtual absl::Status Commit() = 0;
  virtual void Rollback() = 0;

  // Adds `column` (its `definition`, in Dialect tokens) to a table written before it had one;
  // nothing when it has.
  virtual absl::Status AddColumnIfMissing(absl::string_view table, absl::string_view column,
                                          absl::string_view definition) = 0;

  // `sql` with the type tokens spelled for this engine.
  std::string Dialect(absl::string_view sql) const;
  // Runs `component`'s migrations newer than the version the database records for it.
  absl::Status Migrate(absl::string_view component, const std::vector<Migration>& migrations);
  // The version `component`'s schema is at (0: never migrated).
  absl::StatusOr<int> SchemaVersion(absl::string_view component);

  // Callers serialise their use of the connection with this.
  std::mutex& mutex() { return mu_; }

 private:
  std::mutex mu_;
};

// A migration step that runs `sql` (Dialect tokens allowed).
std::function<absl::Status(Database&)> RunSql(std::string sql);

// Runs `body` inside a write transaction (Begin … Commit, Rollback on any error).
template <typename Body>
auto InTransaction(Database& db, Body body) -> decltype(body()) {
  if (absl::Status begun = db.Begin(); !begun.ok()) return begun;
  auto result = body();
  if (!result.ok()) {
    db.Rollback();
    return result;
  }
  if (absl::Status committed = db.Commit(); !committed.ok()) {
    db.Rollback();
    return committed;
  }
  return result;
}

// Where the orchestrator keeps its data, as `--store` takes it: `sqlite:PATH`, a bare PATH
// (SQLite; ":memory:" for tests) or a PostgreSQL URI (`postgresql://user@host:port/db?…`,
// `postgres://…`, libpq's syntax).
struct StoreSpec {
  Engine engine = Engine::kSqlite;
  std::string target;  // the path, or the URI
};
absl::StatusOr<StoreSpec> ParseStoreSpec(absl::string_view spec);
// The spec with any password taken out, for logs.
std::string RedactedStoreSpec(absl::string_view spec);
// `--store_password_file`: the PostgreSQL password, the file's first line, set as PGPASSWORD in
// this process (libpq reads it when it connects; set here it is in no process listing's
// environment, which shows what the process was started with). FAILED_PRECONDITION naming the
// path when the file cannot be read or is empty.
absl::Status UsePasswordFile(const std::string& path);

absl::StatusOr<std::unique_ptr<Database>> OpenSqlite(const std::string& path);
absl::StatusOr<std::unique_ptr<Database>> OpenPostgresql(const std::string& uri);
// Opens what ParseStoreSpec names (INVALID_ARGUMENT for a spec it cannot read).
absl::StatusOr<std::unique_ptr<Database>> Open(absl::string_view spec);

}  // namespace losae::store

#endif  // LOSAE_COMMON_STORE_DATABASE_H_
