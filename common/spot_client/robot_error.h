// One vocabulary for what can go wrong on a robot, so callers decide by kind instead of by message
// text. The client maps Spot's status enums and gRPC codes into it once (spot_errors.cc); the kind
// rides in the absl::Status payload, the canonical code stays meaningful on its own.
#ifndef LOSAE_COMMON_SPOT_CLIENT_ROBOT_ERROR_H_
#define LOSAE_COMMON_SPOT_CLIENT_ROBOT_ERROR_H_

#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace losae::spot {

enum class RobotError {
  kEstopped,         // an estop cut or is cutting the motors
  kLeaseLost,        // the body lease was revoked, taken, or could not be acquired
  kNotPowered,       // motors off (and no estop): power on first
  kImpaired,         // the robot cannot move (fault, fallen, behaviour fault)
  kNotLocalized,     // GraphNav does not know where the robot is on its map
  kNoRoute,          // unknown waypoint or no path to it
  kStuck,            // the robot tried and could not make progress
  kExpired,          // the command's end time passed, or it timed out on the robot
  kNoTimeSync,       // the robot refused a command because time sync is missing or stale
  kTimeout,          // this client waited longer than its deadline
  kRejected,         // the robot refused the request as invalid or unsupported
  kFailed,           // the robot tried and failed (e.g. a grasp)
  kUnavailable,      // the robot or one of its services cannot be reached
  kUnauthenticated,  // wrong credentials or token
  kInternal,         // anything else the robot reported
};

absl::string_view RobotErrorName(RobotError kind);

// A status of the canonical code for `kind`, carrying the kind.
absl::Status MakeRobotError(RobotError kind, absl::string_view message);

// The kind of a failed status: the carried one, or one guessed from the canonical code for statuses
// that did not come from the robot client (UNAVAILABLE, DEADLINE_EXCEEDED, UNAUTHENTICATED).
// nullopt for OK.
std::optional<RobotError> RobotErrorOf(const absl::Status& status);

inline bool IsRobotError(const absl::Status& status, RobotError kind) {
  return RobotErrorOf(status) == kind;
}

// A lease error that knows who holds the lease (the robot's LeaseOwner client name) carries it.
absl::Status WithLeaseHolder(absl::Status status, absl::string_view holder);
std::optional<std::string> LeaseHolderOf(const absl::Status& status);

// Kinds after which trying the same motion again is pointless: the robot cannot move until a person
// or another session acts.
bool StopsAllMotion(RobotError kind);

}  // namespace losae::spot

#endif  // LOSAE_COMMON_SPOT_CLIENT_ROBOT_ERROR_H_
