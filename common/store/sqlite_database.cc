// The SQLite engine: one connection in WAL mode with a busy timeout, prepared statements with
// typed binds.
#include <sqlite3.h>

#include "absl/strings/str_cat.h"
#include "common/store/database.h"

namespace losae::store {
namespace {

class SqliteStatement : public Statement::Impl {
 public:
  SqliteStatement(sqlite3* db, sqlite3_stmt* stmt, std::string sql)
      : db_(db), stmt_(stmt), sql_(std::move(sql)) {}
  ~SqliteStatement() override { sqlite3_finalize(stmt_); }

  void BindText(int index, absl::string_view text) override {
    sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
  }
  void BindBlob(int index, absl::string_view bytes) override {
    sqlite3_bind_blob(stmt_, index, bytes.data(), static_cast<int>(bytes.size()), SQLITE_TRANSIENT);
  }
  void BindInt(int index, int64_t value) override { sqlite3_bind_int64(stmt_, index, value); }
  void BindDouble(int index, double value) override { sqlite3_bind_double(stmt_, index, value); }

  bool Step() override {
    if (done_) return false;
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    done_ = true;
    changes_ = sqlite3_changes(db_);
    if (rc != SQLITE_DONE) {
      status_ = absl::UnavailableError(
          absl::StrCat("sqlite: ", sqlite3_errmsg(db_), " in \"", sql_.substr(0, 60), "\""));
    }
    return false;
  }
  absl::Status status() const override { return status_; }

  std::string Text(int column) const override {
    const auto* p = sqlite3_column_blob(stmt_, column);
    const int n = sqlite3_column_bytes(stmt_, column);
    return p == nullptr ? std::string()
                        : std::string(static_cast<const char*>(p), static_cast<size_t>(n));
  }
  int64_t Int(int column) const override { return sqlite3_column_int64(stmt_, column); }
  double Double(int column) const override { return sqlite3_column_double(stmt_, column); }
  bool IsNull(int column) const override {
    return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
  }
  int64_t Changes() const override { return changes_; }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_;
  std::string sql_;
  absl::Status status_;
  bool done_ = false;
  int64_t changes_ = 0;
};

class SqliteDatabase : public Database {
 public:
  SqliteDatabase(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  ~SqliteDatabase() override { sqlite3_close(db_); }

  Engine engine() const override { return Engine::kSqlite; }
  std::string Describe() const override { return path_; }
  bool SharedWithOtherProcesses() const override { return false; }

  absl::StatusOr<Statement> Prepare(absl::string_view sql) override {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &stmt, nullptr) !=
        SQLITE_OK) {
      return absl::InternalError(
          absl::StrCat("sqlite: ", sqlite3_errmsg(db_), " preparing \"", sql.substr(0, 60), "\""));
    }
    return Statement(std::make_unique<SqliteStatement>(db_, stmt, std::string(sql)));
  }

  absl::Status Exec(absl::string_view sql) override {
    char* error = nullptr;
    const std::string text(sql);
    if (sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
      const std::string message = error != nullptr ? error : "unknown error";
      sqlite3_free(error);
      return absl::UnavailableError(absl::StrCat("sqlite: ", message));
    }
    return absl::OkStatus();
  }

  absl::Status Begin() override { return Exec("BEGIN IMMEDIATE;"); }
  absl::Status Commit() override { return Exec("COMMIT;"); }
  void Rollback() override {
    if (!sqlite3_get_autocommit(db_)) (void)Exec("ROLLBACK;");
  }

  absl::Status AddColumnIfMissing(absl::string_view table, absl::string_view column,
                                  absl::string_view definition) override {
    absl::StatusOr<Statement> columns = Prepare(absl::StrCat("PRAGMA table_info(", table, ")"));
    if (!columns.ok()) return columns.status();
    bool has_column = false;
    while (columns->Step()) has_column = has_column || columns->Text(1) == column;
    if (!columns->status().ok()) return columns->status();
    if (has_column) return absl::OkStatus();
    return Exec(
        absl::StrCat("ALTER TABLE ", table, " ADD COLUMN ", column, " ", Dialect(definition), ";"));
  }

 private:
  sqlite3* db_;
  std::string path_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<Database>> OpenSqlite(const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string message = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return absl::UnavailableError(absl::StrCat("cannot open ", path, ": ", message));
  }
  sqlite3_busy_timeout(db, 5000);
  auto database = std::make_unique<SqliteDatabase>(db, path);
  if (absl::Status s = database->Exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;");
      !s.ok()) {
    return absl::Status(s.code(), absl::StrCat(path, ": ", s.message()));
  }
  return database;
}

}  // namespace losae::store
