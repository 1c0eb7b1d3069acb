#include "services/reasoning/core/score_cache.h"

#include <sqlite3.h>

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "common/hashing/fnv1a.h"

namespace losae::reasoning {
namespace {

absl::Status SqliteError(sqlite3* db, absl::string_view what) {
  return absl::UnavailableError(absl::StrCat("score cache: ", what, ": ", sqlite3_errmsg(db)));
}

// Prepared statement with RAII finalisation.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) { sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr); }
  ~Statement() { sqlite3_finalize(stmt_); }
  sqlite3_stmt* get() { return stmt_; }
  void Bind(int index, const std::string& text) {
    sqlite3_bind_text(stmt_, index, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
  }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

void BindKey(Statement& s, const CacheKey& key) {
  s.Bind(1, key.backend);
  s.Bind(2, key.model);
  s.Bind(3, key.template_hash);
  s.Bind(4, key.kind);
  s.Bind(5, key.target);
  s.Bind(6, key.label);
}

}  // namespace

absl::StatusOr<std::unique_ptr<ScoreCache>> ScoreCache::Open(const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    absl::Status status = SqliteError(db, absl::StrCat("cannot open ", path));
    sqlite3_close(db);
    return status;
  }
  sqlite3_busy_timeout(db, 5000);
  const char* schema =
      "PRAGMA journal_mode=WAL;"
      "PRAGMA synchronous=NORMAL;"
      "CREATE TABLE IF NOT EXISTS llm_scores ("
      "  backend TEXT NOT NULL, model TEXT NOT NULL, template_hash TEXT NOT NULL,"
      "  kind TEXT NOT NULL, target TEXT NOT NULL, label TEXT NOT NULL,"
      "  mean_logprob REAL NOT NULL, answer TEXT NOT NULL, token_count INTEGER NOT NULL,"
      "  created_at TEXT NOT NULL,"
      "  PRIMARY KEY (backend, model, template_hash, kind, target, label));";
  char* error = nullptr;
  if (sqlite3_exec(db, schema, nullptr, nullptr, &error) != SQLITE_OK) {
    absl::Status status = absl::UnavailableError(absl::StrCat(
        "score cache: cannot create the schema in ", path, ": ", error == nullptr ? "" : error));
    sqlite3_free(error);
    sqlite3_close(db);
    return status;
  }
  return std::unique_ptr<ScoreCache>(new ScoreCache(db));
}

ScoreCache::~ScoreCache() { sqlite3_close(db_); }

absl::StatusOr<std::optional<CachedAnswer>> ScoreCache::Get(const CacheKey& key) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement s(db_,
              "SELECT mean_logprob, answer, token_count FROM llm_scores WHERE backend = ?1 AND "
              "model = ?2 AND template_hash = ?3 AND kind = ?4 AND target = ?5 AND label = ?6");
  if (s.get() == nullptr) return SqliteError(db_, "prepare");
  BindKey(s, key);
  const int rc = sqlite3_step(s.get());
  if (rc == SQLITE_DONE) return std::optional<CachedAnswer>();
  if (rc != SQLITE_ROW) return SqliteError(db_, "read");
  CachedAnswer answer;
  answer.mean_logprob = sqlite3_column_double(s.get(), 0);
  const unsigned char* text = sqlite3_column_text(s.get(), 1);
  answer.answer = text == nullptr ? "" : reinterpret_cast<const char*>(text);
  answer.token_count = sqlite3_column_int(s.get(), 2);
  return std::optional<CachedAnswer>(answer);
}

absl::Status ScoreCache::Put(const CacheKey& key, const CachedAnswer& answer) {
  std::lock_guard<std::mutex> lock(mu_);
  Statement s(db_,
              "INSERT OR REPLACE INTO llm_scores (backend, model, template_hash, kind, target, "
              "label, mean_logprob, answer, token_count, created_at) "
              "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
  if (s.get() == nullptr) return SqliteError(db_, "prepare");
  BindKey(s, key);
  sqlite3_bind_double(s.get(), 7, answer.mean_logprob);
  s.Bind(8, answer.answer);
  sqlite3_bind_int(s.get(), 9, answer.token_count);
  s.Bind(10, absl::FormatTime(absl::RFC3339_sec, absl::Now(), absl::UTCTimeZone()));
  if (sqlite3_step(s.get()) != SQLITE_DONE) return SqliteError(db_, "write");
  return absl::OkStatus();
}

absl::StatusOr<long> ScoreCache::Size() {
  std::lock_guard<std::mutex> lock(mu_);
  Statement s(db_, "SELECT COUNT(*) FROM llm_scores");
  if (s.get() == nullptr || sqlite3_step(s.get()) != SQLITE_ROW) return SqliteError(db_, "count");
  return static_cast<long>(sqlite3_column_int64(s.get(), 0));
}

CachingScorer::CachingScorer(std::shared_ptr<Scorer> inner, std::shared_ptr<ScoreCache> cache,
                             std::string template_hash, bool cache_only, LlmObserver* observer)
    : inner_(std::move(inner)),
      cache_(std::move(cache)),
      template_hash_(std::move(template_hash)),
      cache_only_(cache_only),
      observer_(observer != nullptr ? observer : &NoLlmObserver()) {}

absl::StatusOr<ScoreResult> CachingScorer::Score(absl::string_view kind, absl::string_view target,
                                                 const std::vector<std::string>& labels,
                                                 absl::Time deadline) {
  ScoreResult result;
  result.backend = std::string(name());
  result.model = inner_->model();
  result.scores.resize(labels.size());
  std::vector<std::string> missing;
  std::vector<size_t> missing_at;
  // One prompt over all labels: a label's answer holds only with the same companions.
  const bool whole_set = kind == "object" && inner_->ScoresDependOnTheSet();
  std::string keyed_kind(kind);
  if (whole_set) {
    std::vector<std::string> sorted = labels;
    std::sort(sorted.begin(), sorted.end());
    absl::StrAppend(&keyed_kind, ":set:", absl::Hex(hashing::Fnv1aParts(sorted), absl::kZeroPad16));
  }
  auto key_for = [&](const std::string& label) {
    return CacheKey{std::string(inner_->name()),
                    inner_->model(),
                    template_hash_,
                    keyed_kind,
                    std::string(target),
                    label};
  };
  for (size_t i = 0; i < labels.size(); ++i) {
    LabelScore& score = result.scores[i];
    score.label = labels[i];
    absl::StatusOr<std::optional<CachedAnswer>> hit = cache_->Get(key_for(labels[i]));
    if (hit.ok() && hit->has_value()) {
      observer_->CacheHit();
      score.mean_logprob = (*hit)->mean_logprob;
      score.answer = (*hit)->answer;
      score.token_count = (*hit)->token_count;
      score.cached = true;
      continue;
    }
    observer_->CacheMiss();
    if (cache_only_) {
      score.error = "not in the cache (cache-only mode)";
      continue;
    }
    missing.push_back(labels[i]);
    missing_at.push_back(i);
  }
  if (whole_set && !missing.empty() && missing.size() < labels.size()) {
    missing = labels;
    missing_at.clear();
    for (size_t i = 0; i < labels.size(); ++i) missing_at.push_back(i);
  }
  if (!missing.empty()) {
    absl::StatusOr<ScoreResult> fresh = kind == "room"
                                            ? inner_->ScoreRooms(target, missing, deadline)
                                            : inner_->ScoreObjects(target, missing, deadline);
    if (!fresh.ok()) return fresh.status();
    for (size_t k = 0; k < missing.size(); ++k) {
      LabelScore& score = result.scores[missing_at[k]];
      score = fresh->scores[k];
      if (score.error.empty()) {
        (void)cache_->Put(key_for(score.label),
                          CachedAnswer{score.mean_logprob, score.answer, score.token_count});
      }
    }
  }
  if (absl::Status status = NormalizeScores(result.scores); !status.ok()) return status;
  return result;
}

absl::StatusOr<ScoreResult> CachingScorer::ScoreObjects(absl::string_view target,
                                                        const std::vector<std::string>& labels,
                                                        absl::Time deadline) {
  return Score("object", target, labels, deadline);
}

absl::StatusOr<ScoreResult> CachingScorer::ScoreRooms(absl::string_view target,
                                                      const std::vector<std::string>& rooms,
                                                      absl::Time deadline) {
  return Score("room", target, rooms, deadline);
}

}  // namespace losae::reasoning
