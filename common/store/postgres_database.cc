// The PostgreSQL engine, through libpq: one connection, statements sent with their parameters
// (text, blobs as binary bytea), results read as text. The connection is re-established with a
// backoff once lost; until then each call is UNAVAILABLE naming the server, not the password.
#include <libpq-fe.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "common/store/database.h"

namespace losae::store {
namespace {

constexpr unsigned kByteaOid = 17;
// The key of the advisory lock every write transaction of the orchestrator's data takes
// ("LOSAE" in ASCII): one writer at a time across every process sharing the database.
constexpr int64_t kWriteLockKey = 0x4c4f534145;

constexpr absl::Duration kFirstBackoff = absl::Milliseconds(100);
constexpr absl::Duration kMaxBackoff = absl::Seconds(5);

// SQLite's `?` / `?N` parameters as PostgreSQL's `$N` (outside quoted text).
std::string NumberedParameters(absl::string_view sql) {
  std::string out;
  out.reserve(sql.size() + 8);
  int highest = 0;
  char quote = 0;
  for (size_t i = 0; i < sql.size(); ++i) {
    const char c = sql[i];
    if (quote != 0) {
      out.push_back(c);
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '\'' || c == '"') {
      quote = c;
      out.push_back(c);
      continue;
    }
    if (c != '?') {
      out.push_back(c);
      continue;
    }
    size_t j = i + 1;
    while (j < sql.size() && absl::ascii_isdigit(static_cast<unsigned char>(sql[j]))) ++j;
    int number = highest + 1;
    if (j > i + 1) (void)absl::SimpleAtoi(sql.substr(i + 1, j - i - 1), &number);
    highest = std::max(highest, number);
    absl::StrAppend(&out, "$", number);
    i = j - 1;
  }
  return out;
}

// user@host:port/dbname from the URI, without its password.
std::string DescribeUri(const std::string& uri) {
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(uri.c_str(), &error);
  if (options == nullptr) {
    PQfreemem(error);
    return "postgresql (an unreadable URI)";
  }
  std::string user, host = "localhost", port = "5432", dbname;
  for (PQconninfoOption* o = options; o->keyword != nullptr; ++o) {
    if (o->val == nullptr || *o->val == '\0') continue;
    const absl::string_view key = o->keyword;
    if (key == "user") user = o->val;
    if (key == "host") host = o->val;
    if (key == "port") port = o->val;
    if (key == "dbname") dbname = o->val;
  }
  PQconninfoFree(options);
  return absl::StrCat("postgresql ", user.empty() ? "" : absl::StrCat(user, "@"), host, ":", port,
                      "/", dbname);
}

void IgnoreNotice(void*, const char*) {}

struct Parameter {
  std::string value;
  bool binary = false;
  bool set = false;
};

class PostgresDatabase;

class PostgresStatement : public Statement::Impl {
 public:
  PostgresStatement(PostgresDatabase* db, std::string sql) : db_(db), sql_(std::move(sql)) {}
  ~PostgresStatement() override {
    if (result_ != nullptr) PQclear(result_);
  }

  void BindText(int index, absl::string_view text) override {
    Set(index, std::string(text), false);
  }
  void BindBlob(int index, absl::string_view bytes) override {
    Set(index, std::string(bytes), true);
  }
  void BindInt(int index, int64_t value) override { Set(index, absl::StrCat(value), false); }
  void BindDouble(int index, double value) override {
    std::string text;
    if (std::isnan(value)) {
      text = "NaN";
    } else if (std::isinf(value)) {
      text = value > 0 ? "Infinity" : "-Infinity";
    } else {
      text = absl::StrFormat("%.17g", value);
    }
    Set(index, std::move(text), false);
  }

  bool Step() override;
  absl::Status status() const override { return status_; }

  std::string Text(int column) const override {
    if (!HasValue(column)) return "";
    const char* value = PQgetvalue(result_, row_, column);
    if (PQftype(result_, column) == kByteaOid) {
      size_t length = 0;
      unsigned char* bytes =
          PQunescapeBytea(reinterpret_cast<const unsigned char*>(value), &length);
      if (bytes == nullptr) return "";
      std::string out(reinterpret_cast<const char*>(bytes), length);
      PQfreemem(bytes);
      return out;
    }
    return std::string(value, static_cast<size_t>(PQgetlength(result_, row_, column)));
  }
  int64_t Int(int column) const override {
    if (!HasValue(column)) return 0;
    const absl::string_view text = PQgetvalue(result_, row_, column);
    int64_t value = 0;
    if (absl::SimpleAtoi(text, &value)) return value;
    double real = 0;
    if (absl::SimpleAtod(text, &real)) return static_cast<int64_t>(real);
    return text == "t" ? 1 : 0;
  }
  double Double(int column) const override {
    if (!HasValue(column)) return 0;
    double value = 0;
    return absl::SimpleAtod(PQgetvalue(result_, row_, column), &value) ? value : 0;
  }
  bool IsNull(int column) const override { return !HasValue(column); }
  int64_t Changes() const override { return changes_; }

 private:
  void Set(int index, std::string value, bool binary) {
    if (index < 1 || executed_) return;
    if (params_.size() < static_cast<size_t>(index)) params_.resize(index);
    params_[index - 1] = {std::move(value), binary, true};
  }
  bool HasValue(int column) const {
    return result_ != nullptr && row_ >= 0 && row_ < rows_ && column >= 0 &&
           column < PQnfields(result_) && !PQgetisnull(result_, row_, column);
  }

  PostgresDatabase* db_;
  std::string sql_;
  std::vector<Parameter> params_;
  PGresult* result_ = nullptr;
  bool executed_ = false;
  int row_ = -1;
  int rows_ = 0;
  int64_t changes_ = 0;
  absl::Status status_;
};

class PostgresDatabase : public Database {
 public:
  PostgresDatabase(std::string uri, std::string description)
      : uri_(std::move(uri)), description_(std::move(description)) {}
  ~PostgresDatabase() override {
    if (conn_ != nullptr) PQfinish(conn_);
  }

  Engine engine() const override { return Engine::kPostgresql; }
  std::string Describe() const override { return description_; }
  bool SharedWithOtherProcesses() const override { return true; }

  absl::StatusOr<Statement> Prepare(absl::string_view sql) override {
    return Statement(std::make_unique<PostgresStatement>(this, NumberedParameters(sql)));
  }

  absl::Status Exec(absl::string_view sql) override {
    absl::StatusOr<PGresult*> result = Run(std::string(sql), nullptr);
    if (!result.ok()) return result.status();
    PQclear(*result);
    return absl::OkStatus();
  }

  absl::Status Begin() override {
    if (absl::Status s = Exec("BEGIN"); !s.ok()) return s;
    in_transaction_ = true;
    transaction_generation_ = generation_;
    if (absl::Status s = Exec(absl::StrCat("SELECT pg_advisory_xact_lock(", kWriteLockKey, ")"));
        !s.ok()) {
      Rollback();
      return s;
    }
    return absl::OkStatus();
  }
  absl::Status Commit() override {
    absl::Status s = Exec("COMMIT");
    in_transaction_ = false;
    return s;
  }
  void Rollback() override {
    const bool same_connection = in_transaction_ && transaction_generation_ == generation_;
    in_transaction_ = false;
    if (same_connection && conn_ != nullptr && PQstatus(conn_) == CONNECTION_OK) {
      PQclear(PQexec(conn_, "ROLLBACK"));
    }
  }

  absl::Status AddColumnIfMissing(absl::string_view table, absl::string_view column,
                                  absl::string_view definition) override {
    return Exec(absl::StrCat("ALTER TABLE ", table, " ADD COLUMN IF NOT EXISTS ", column, " ",
                             Dialect(definition)));
  }

  // Connects, or reconnects after a loss once the backoff allows.
  absl::Status EnsureConnected() {
    if (conn_ != nullptr && PQstatus(conn_) == CONNECTION_OK) return absl::OkStatus();
    const absl::Time now = absl::Now();
    if (now < next_attempt_) {
      return absl::UnavailableError(absl::StrCat(
          description_, " is unreachable (", last_error_, "); next attempt in ",
          absl::FormatDuration(absl::Ceil(next_attempt_ - now, absl::Milliseconds(1)))));
    }
    if (conn_ == nullptr) {
      conn_ = Connect();
    } else {
      PQreset(conn_);
    }
    if (conn_ != nullptr && PQstatus(conn_) == CONNECTION_OK) {
      PQsetNoticeProcessor(conn_, IgnoreNotice, nullptr);
      ++generation_;
      backoff_ = kFirstBackoff;
      next_attempt_ = absl::InfinitePast();
      return absl::OkStatus();
    }
    last_error_ = conn_ != nullptr ? Trimmed(PQerrorMessage(conn_)) : "out of memory";
    next_attempt_ = now + backoff_;
    backoff_ = std::min(backoff_ * 2, kMaxBackoff);
    return absl::UnavailableError(absl::StrCat("cannot reach ", description_, ": ", last_error_));
  }

  // Sends `sql`: with `params` through PQexecParams (one statement), else PQexec (a script). A
  // connection found dead by the statement (the server restarted since the last call) is made
  // again and the statement sent once more, unless it was inside a transaction (whose earlier
  // statements the new connection never saw).
  absl::StatusOr<PGresult*> Run(const std::string& sql, const std::vector<Parameter>* params) {
    absl::StatusOr<PGresult*> result = RunOnce(sql, params);
    if (!result.ok() && result.status().code() == absl::StatusCode::kUnavailable &&
        !in_transaction_ && conn_ != nullptr && PQstatus(conn_) != CONNECTION_OK &&
        connected_before_) {
      connected_before_ = false;  // once: a server that is down stays UNAVAILABLE
      return RunOnce(sql, params);
    }
    return result;
  }

  absl::StatusOr<PGresult*> RunOnce(const std::string& sql, const std::vector<Parameter>* params) {
    if (absl::Status connected = EnsureConnected(); !connected.ok()) return connected;
    if (in_transaction_ && transaction_generation_ != generation_) {
      return absl::UnavailableError(
          absl::StrCat("the connection to ", description_,
                       " was lost inside a transaction; nothing of it was written"));
    }
    connected_before_ = true;  // the connection was up when this statement was sent
    PGresult* result = nullptr;
    if (params == nullptr) {
      result = PQexec(conn_, sql.c_str());
    } else {
      std::vector<const char*> values;
      std::vector<int> lengths, formats;
      std::vector<unsigned> types;
      for (const Parameter& p : *params) {
        values.push_back(p.set ? p.value.data() : nullptr);
        lengths.push_back(static_cast<int>(p.value.size()));
        formats.push_back(p.binary ? 1 : 0);
        types.push_back(p.binary ? kByteaOid : 0);
      }
      result = PQexecParams(conn_, sql.c_str(), static_cast<int>(values.size()), types.data(),
                            values.data(), lengths.data(), formats.data(), 0);
    }
    const ExecStatusType state = result != nullptr ? PQresultStatus(result) : PGRES_FATAL_ERROR;
    if (state == PGRES_COMMAND_OK || state == PGRES_TUPLES_OK) return result;
    const std::string message =
        Trimmed(result != nullptr ? PQresultErrorMessage(result) : PQerrorMessage(conn_));
    const char* code = result != nullptr ? PQresultErrorField(result, PG_DIAG_SQLSTATE) : nullptr;
    const std::string sqlstate = code != nullptr ? code : "";
    if (result != nullptr) PQclear(result);
    const std::string where = absl::StrCat(" in \"", sql.substr(0, 60), "\"");
    if (PQstatus(conn_) != CONNECTION_OK || sqlstate.rfind("08", 0) == 0 ||
        sqlstate.rfind("57P", 0) == 0) {
      last_error_ = message;
      return absl::UnavailableError(absl::StrCat("lost ", description_, ": ", message, where));
    }
    if (sqlstate == "40001" || sqlstate == "40P01") {
      return absl::AbortedError(absl::StrCat("postgresql: ", message, where));
    }
    return absl::InternalError(absl::StrCat("postgresql ", sqlstate, ": ", message, where));
  }

 private:
  static std::string Trimmed(const char* text) {
    return std::string(absl::StripTrailingAsciiWhitespace(text == nullptr ? "" : text));
  }

  PGconn* Connect() const {
    // Defaults before the URI, so that what it says wins: a bounded connect, dead peers noticed
    // within seconds (a hung farm link must not hang an episode), statements bounded.
    const char* keywords[] = {"connect_timeout",  "keepalives",
                              "keepalives_idle",  "keepalives_interval",
                              "keepalives_count", "tcp_user_timeout",
                              "application_name", "options",
                              "dbname",           nullptr};
    const char* values[] = {"5",
                            "1",
                            "10",
                            "5",
                            "3",
                            "15000",
                            "losae-orchestrator",
                            "-c statement_timeout=30000",
                            uri_.c_str(),
                            nullptr};
    return PQconnectdbParams(keywords, values, 1);
  }

  const std::string uri_;
  const std::string description_;
  PGconn* conn_ = nullptr;
  int64_t generation_ = 0;  // connections made
  bool connected_before_ = false;
  bool in_transaction_ = false;
  int64_t transaction_generation_ = 0;
  absl::Time next_attempt_ = absl::InfinitePast();
  absl::Duration backoff_ = kFirstBackoff;
  std::string last_error_;
};

bool PostgresStatement::Step() {
  if (!executed_) {
    executed_ = true;
    absl::StatusOr<PGresult*> result = db_->Run(sql_, &params_);
    if (!result.ok()) {
      status_ = result.status();
      return false;
    }
    result_ = *result;
    rows_ = PQntuples(result_);
    const char* changed = PQcmdTuples(result_);
    if (changed != nullptr && *changed != '\0') (void)absl::SimpleAtoi(changed, &changes_);
  }
  if (row_ + 1 >= rows_) {
    row_ = rows_;
    return false;
  }
  ++row_;
  return true;
}

}  // namespace

absl::StatusOr<std::unique_ptr<Database>> OpenPostgresql(const std::string& uri) {
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(uri.c_str(), &error);
  if (options == nullptr) {
    const std::string message =
        error != nullptr ? std::string(absl::StripTrailingAsciiWhitespace(error)) : "unreadable";
    PQfreemem(error);
    return absl::InvalidArgumentError(
        absl::StrCat("the PostgreSQL URI ", RedactedStoreSpec(uri), " is invalid: ", message));
  }
  PQconninfoFree(options);
  auto database = std::make_unique<PostgresDatabase>(uri, DescribeUri(uri));
  // A server still starting (the compose stack starts both at once) gets a few seconds.
  absl::Status connected;
  for (int attempt = 0; attempt < 6; ++attempt) {
    connected = database->EnsureConnected();
    if (connected.ok()) return database;
    absl::SleepFor(kFirstBackoff * (1 << attempt));
  }
  return connected;
}

}  // namespace losae::store
