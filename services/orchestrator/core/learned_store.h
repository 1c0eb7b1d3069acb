// What the orchestrator learns from its finished episodes, in the store beside them: each robot's
// time observations (search::TimeObservations, keyed by the robot's address) and its ETAs against
// what the episodes took (search::EtaRecord), and, for the farm
// the store belongs to, one calibration sample per SUCCEEDED episode (the belief it started from
// and where the target was found, and how often that place was searched in vain first). Both
// survive restarts; both are only ever added to.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_LEARNED_STORE_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_LEARNED_STORE_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/search/calibration.h"
#include "common/search/time_learning.h"
#include "common/store/database.h"
#include "losae/v1/orchestrator.pb.h"

namespace losae::orchestrator {

class LearnedStore {
 public:
  // `store_spec` as store::Open takes it.
  static absl::StatusOr<std::unique_ptr<LearnedStore>> Open(const std::string& store_spec);

  // Empty observations for a robot never seen.
  absl::StatusOr<search::TimeObservations> TimesOf(const std::string& robot);
  // Merges one episode's observations into the robot's (in one transaction).
  absl::Status AddTimes(const std::string& robot, const search::TimeObservations& episode);

  // The first ETA of a finished episode beside what it took (search::EtaRecord), per robot.
  absl::Status AddEtaRecord(const std::string& robot, const search::EtaRecord& record);
  // The robot's newest `limit`, oldest first.
  absl::StatusOr<std::vector<search::EtaRecord>> EtaRecords(const std::string& robot, int limit);

  // One sample per episode id (a second one for the same id replaces it).
  absl::Status AddCalibrationSample(const std::string& episode_id,
                                    const search::CalibrationSample& sample);
  // The newest `limit`, oldest first.
  absl::StatusOr<std::vector<search::CalibrationSample>> CalibrationSamples(int limit);

 private:
  explicit LearnedStore(std::unique_ptr<store::Database> db) : db_(std::move(db)) {}
  std::unique_ptr<store::Database> db_;
};

// The time model `robot`'s next search prices with: `defaults` updated by the observations
// stored for it (none when `store` is null, `learn` is false or the store cannot be read), and
// those observations.
struct LearnedTimes {
  search::TimeModel model;
  search::TimeObservations seen;
};
LearnedTimes TimesToPriceWith(LearnedStore* store, const std::string& robot,
                              const search::TimeModel& defaults, bool learn);
// The model and how many observations it rests on (the ETA's correction is the episode's).
void TimeModelToProto(const LearnedTimes& times, v1::TimeModel* out);

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_LEARNED_STORE_H_
