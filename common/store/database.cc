#include "common/store/database.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"

namespace losae::store {

const char* EngineName(Engine engine) {
  return engine == Engine::kPostgresql ? "postgresql" : "sqlite";
}

std::string Database::Dialect(absl::string_view sql) const {
  if (engine() == Engine::kPostgresql) {
    return absl::StrReplaceAll(sql, {{"{ID}", "BIGSERIAL PRIMARY KEY"},
                                     {"{INT}", "BIGINT"},
                                     {"{REAL}", "DOUBLE PRECISION"},
                                     {"{BLOB}", "BYTEA"},
                                     {"{ROWID}", "rowid BIGSERIAL PRIMARY KEY,"}});
  }
  return absl::StrReplaceAll(sql, {{"{ID}", "INTEGER PRIMARY KEY AUTOINCREMENT"},
                                   {"{INT}", "INTEGER"},
                                   {"{REAL}", "REAL"},
                                   {"{BLOB}", "BLOB"},
                                   {"{ROWID}", ""}});
}

namespace {

constexpr char kMigrationsTable[] =
    "CREATE TABLE IF NOT EXISTS schema_migrations (component TEXT PRIMARY KEY, version {INT} NOT "
    "NULL, applied {REAL})";

// The version recorded for `component`; the table must exist.
absl::StatusOr<int> RecordedVersion(Database& db, absl::string_view component) {
  absl::StatusOr<Statement> select =
      db.Prepare("SELECT version FROM schema_migrations WHERE component = ?");
  if (!select.ok()) return select.status();
  select->Bind(1, component);
  int version = 0;
  if (select->Step()) version = static_cast<int>(select->Int(0));
  if (!select->status().ok()) return select->status();
  return version;
}

}  // namespace

absl::StatusOr<int> Database::SchemaVersion(absl::string_view component) {
  if (absl::Status made = Exec(Dialect(kMigrationsTable)); !made.ok()) return made;
  return RecordedVersion(*this, component);
}

absl::Status Database::Migrate(absl::string_view component,
                               const std::vector<Migration>& migrations) {
  std::vector<const Migration*> ordered;
  for (const Migration& m : migrations) ordered.push_back(&m);
  std::sort(ordered.begin(), ordered.end(),
            [](const Migration* a, const Migration* b) { return a->version < b->version; });
  return InTransaction(*this, [&]() -> absl::Status {
    if (absl::Status made = Exec(Dialect(kMigrationsTable)); !made.ok()) return made;
    absl::StatusOr<int> version = RecordedVersion(*this, component);
    if (!version.ok()) return version.status();
    for (const Migration* m : ordered) {
      if (m->version <= *version) continue;
      if (absl::Status applied = m->apply(*this); !applied.ok()) {
        return absl::Status(applied.code(),
                            absl::StrCat(Describe(), ": migration ", component, " ", m->version,
                                         " (", m->description, "): ", applied.message()));
      }
      absl::StatusOr<Statement> record = Prepare(
          "INSERT INTO schema_migrations (component, version, applied) VALUES (?, ?, ?) "
          "ON CONFLICT(component) DO UPDATE SET version = excluded.version, applied = "
          "excluded.applied");
      if (!record.ok()) return record.status();
      record->Bind(1, component)
          .Bind(2, static_cast<int64_t>(m->version))
          .Bind(3, absl::ToDoubleSeconds(absl::Now() - absl::UnixEpoch()));
      if (absl::Status s = record->Run(); !s.ok()) return s;
    }
    return absl::OkStatus();
  });
}

std::function<absl::Status(Database&)> RunSql(std::string sql) {
  return [sql = std::move(sql)](Database& db) { return db.Exec(db.Dialect(sql)); };
}

absl::StatusOr<StoreSpec> ParseStoreSpec(absl::string_view spec) {
  if (spec.empty())
    return absl::InvalidArgumentError("the store is empty: give sqlite:PATH or postgresql://…");
  if (absl::StartsWith(spec, "postgresql://") || absl::StartsWith(spec, "postgres://")) {
    return StoreSpec{Engine::kPostgresql, std::string(spec)};
  }
  if (absl::ConsumePrefix(&spec, "sqlite:")) {
    if (spec.empty()) return absl::InvalidArgumentError("sqlite: needs a path (sqlite:PATH)");
    return StoreSpec{Engine::kSqlite, std::string(spec)};
  }
  if (const size_t scheme = spec.find("://"); scheme != absl::string_view::npos) {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown store \"", spec.substr(0, scheme),
                     "://\": the engines are sqlite:PATH and postgresql://…"));
  }
  return StoreSpec{Engine::kSqlite, std::string(spec)};
}

absl::Status UsePasswordFile(const std::string& path) {
  std::ifstream in(path);
  std::string password;
  if (!in || !std::getline(in, password) || password.empty())
    return absl::FailedPreconditionError(absl::StrCat("cannot read the store password file ", path));
  setenv("PGPASSWORD", password.c_str(), 1);
  return absl::OkStatus();
}

std::string RedactedStoreSpec(absl::string_view spec) {
  std::string out(spec);
  const size_t scheme = out.find("://");
  if (scheme == std::string::npos || !absl::StartsWith(out, "postgres")) return out;
  // user:password@ in the authority.
  const size_t authority = scheme + 3;
  const size_t authority_end = std::min(out.find('/', authority), out.find('?', authority));
  const size_t at = out.rfind('@', authority_end == std::string::npos ? out.size() : authority_end);
  if (at != std::string::npos && at >= authority) {
    const size_t colon = out.find(':', authority);
    if (colon != std::string::npos && colon < at) out.replace(colon + 1, at - colon - 1, "***");
  }
  // password=… among the parameters.
  const size_t query = out.find('?');
  if (query == std::string::npos) return out;
  std::vector<std::string> parameters = absl::StrSplit(out.substr(query + 1), '&');
  for (std::string& parameter : parameters) {
    if (absl::StartsWith(parameter, "password=")) parameter = "password=***";
  }
  return absl::StrCat(out.substr(0, query + 1), absl::StrJoin(parameters, "&"));
}

absl::StatusOr<std::unique_ptr<Database>> Open(absl::string_view spec) {
  absl::StatusOr<StoreSpec> parsed = ParseStoreSpec(spec);
  if (!parsed.ok()) return parsed.status();
  return parsed->engine == Engine::kPostgresql ? OpenPostgresql(parsed->target)
                                               : OpenSqlite(parsed->target);
}

}  // namespace losae::store
