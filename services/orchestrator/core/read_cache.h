// Results of a store's reads, kept until its next write. The store has one SQLite connection behind
// one mutex, and a fleet of tablets polling the same lists while an episode runs queued on it: under
// 200 closed-loop readers the database-bound reads had a p99 of 107-215 ms against 39 ms for a read
// served from memory (tests/benchmarks/orchestrator_benchmark). A hit takes only this cache's mutex,
// for a lookup.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_READ_CACHE_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_READ_CACHE_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "absl/container/flat_hash_map.h"
#include "absl/status/statusor.h"

namespace losae::orchestrator {

template <typename Value>
class ReadCache {
 public:
  // Past this many distinct reads (pages, filters) the cache starts over rather than grow.
  explicit ReadCache(size_t capacity = 64) : capacity_(capacity) {}

  // The result of `key` since the last write, else `query()` run under `db_mutex` and kept. The
  // cache is looked at again once the mutex is held, so readers that queued behind the same miss
  // take its result instead of querying in turn.
  template <typename Query>
  absl::StatusOr<Value> Read(const std::string& key, std::mutex& db_mutex, Query query) {
    if (std::shared_ptr<const Value> hit = Find(key)) return *hit;
    std::lock_guard<std::mutex> lock(db_mutex);
    if (std::shared_ptr<const Value> hit = Find(key)) return *hit;
    const uint64_t read_at = generation();
    absl::StatusOr<Value> value = query();
    if (value.ok()) Insert(key, read_at, *value);
    return value;
  }

  // Null when `key` was not read since the last write.
  std::shared_ptr<const Value> Find(const std::string& key) const {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = entries_.find(key);
    return it == entries_.end() ? nullptr : it->second;
  }

  // The write count; a read takes it before it queries, and `Insert` drops a result that a write
  // overtook.
  uint64_t generation() const {
    std::lock_guard<std::mutex> lock(mu_);
    return generation_;
  }

  void Insert(const std::string& key, uint64_t read_at_generation, Value value) {
    std::lock_guard<std::mutex> lock(mu_);
    if (!enabled_ || read_at_generation != generation_) return;
    if (entries_.size() >= capacity_) entries_.clear();
    entries_[key] = std::make_shared<const Value>(std::move(value));
  }

  // Keeps nothing from now on: for a database other processes write too, whose writes this
  // cache would not see.
  void Disable() {
    std::lock_guard<std::mutex> lock(mu_);
    enabled_ = false;
    entries_.clear();
  }

  // Every write calls this (inside the write's own lock, so no read of the old rows can be cached
  // after it).
  void Invalidate() {
    std::lock_guard<std::mutex> lock(mu_);
    ++generation_;
    entries_.clear();
  }

 private:
  const size_t capacity_;
  mutable std::mutex mu_;
  uint64_t generation_ = 0;
  bool enabled_ = true;
  absl::flat_hash_map<std::string, std::shared_ptr<const Value>> entries_;
};

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_READ_CACHE_H_
