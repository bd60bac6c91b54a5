// Hand poses on the enclosure as commands (thesis §5.4.1, Tables 5.1–5.2), debounced so that
// a hand held for several frames is one command.
//
// Table 5.2 counts the touches in the UP region: C = 1 stops the vehicle and ends guide-line
// following; C even stops; C odd ≥ 3 goes forward. The table leaves C = 2 undefined; by its
// parity rule it is a stop, i.e. a confirmation of the stop of C = 1 (ERRATA 17) — reported as
// kStop with `confirmation` set, so the command log shows it. DOWN ends hand guidance and
// restarts guide-line following (and resets C); LEFT / RIGHT turn; LEFT and RIGHT together
// end the learning and save the path.
#pragma once

#include <optional>
#include <string_view>

namespace omniguide::vision {

/// What the hand detector saw in one frame.
enum class HandSighting { kNone, kUp, kDown, kLeft, kRight, kLeftRight };

enum class GuidanceCommand {
  kStopAndEndGuideLine,  ///< UP, C = 1
  kStop,                 ///< UP, C even (C = 2: confirmation, ERRATA 17)
  kGoForward,            ///< UP, C odd ≥ 3
  kTurnLeft,
  kTurnRight,
  kResumeGuideLine,  ///< DOWN
  kFinishLearning,   ///< LEFT and RIGHT
};
std::string_view ToString(GuidanceCommand command);

struct CommandEvent {
  GuidanceCommand command = GuidanceCommand::kStop;
  int up_count = 0;           ///< C after this command (UP commands)
  bool confirmation = false;  ///< the C = 2 case
};

struct HandCommandOptions {
  /// Consecutive frames of one sighting before it is a command. Frames the camera lost count
  /// toward it when a sighting stands on each side of them (the hand was there before and
  /// after: a 1 s hold at 5 Hz with 20 % of frames lost was seen only twice in 6 % of holds,
  /// and the teacher's LEFT + RIGHT went unread) — but one sighting alone is never a command.
  int frames_to_accept = 3;
  int frames_to_release = 2;  ///< frames without a hand before the next command can start
  bool IsValid() const { return frames_to_accept >= 1 && frames_to_release >= 1; }
};

class HandCommandDecoder {
 public:
  explicit HandCommandDecoder(HandCommandOptions options = {}) : options_(options) {}

  /// Feeds one frame's sighting; returns the command it completes, if any.
  std::optional<CommandEvent> Update(HandSighting sighting);
  /// A frame the camera lost: neither a hand nor no hand. It bridges two sightings of one
  /// hand (see frames_to_accept) and releases nothing.
  void MissedFrame();
  int up_count() const { return up_count_; }

 private:
  CommandEvent Decode(HandSighting sighting);

  HandCommandOptions options_;
  HandSighting candidate_ = HandSighting::kNone;
  int candidate_frames_ = 0;  // frames that saw the candidate
  int missed_frames_ = 0;     // frames lost since the candidate was last seen
  int bridged_frames_ = 0;    // lost frames between sightings of the candidate
  int empty_frames_ = 0;
  bool armed_ = true;  // false after a command until the hand has been away long enough
  int up_count_ = 0;
};

}  // namespace omniguide::vision
