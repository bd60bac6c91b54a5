#include "omniguide/vision/hand_commands.h"

namespace omniguide::vision {

std::string_view ToString(GuidanceCommand command) {
  switch (command) {
    case GuidanceCommand::kStopAndEndGuideLine:
      return "stop_and_end_guide_line";
    case GuidanceCommand::kStop:
      return "stop";
    case GuidanceCommand::kGoForward:
      return "go_forward";
    case GuidanceCommand::kTurnLeft:
      return "turn_left";
    case GuidanceCommand::kTurnRight:
      return "turn_right";
    case GuidanceCommand::kResumeGuideLine:
      return "resume_guide_line";
    case GuidanceCommand::kFinishLearning:
      return "finish_learning";
  }
  return "unknown";
}

CommandEvent HandCommandDecoder::Decode(HandSighting sighting) {
  CommandEvent event;
  switch (sighting) {
    case HandSighting::kUp:
      ++up_count_;
      event.up_count = up_count_;
      if (up_count_ == 1) {
        event.command = GuidanceCommand::kStopAndEndGuideLine;
      } else if (up_count_ % 2 == 0) {
        event.command = GuidanceCommand::kStop;
        event.confirmation = up_count_ == 2;
      } else {
        event.command = GuidanceCommand::kGoForward;
      }
      break;
    case HandSighting::kDown:
      up_count_ = 0;
      event.command = GuidanceCommand::kResumeGuideLine;
      break;
    case HandSighting::kLeft:
      event.command = GuidanceCommand::kTurnLeft;
      break;
    case HandSighting::kRight:
      event.command = GuidanceCommand::kTurnRight;
      break;
    case HandSighting::kLeftRight:
      event.command = GuidanceCommand::kFinishLearning;
      break;
    case HandSighting::kNone:
      break;
  }
  return event;
}

void HandCommandDecoder::MissedFrame() {
  if (candidate_ != HandSighting::kNone) ++missed_frames_;
}

std::optional<CommandEvent> HandCommandDecoder::Update(HandSighting sighting) {
  if (sighting == HandSighting::kNone) {
    candidate_ = HandSighting::kNone;
    candidate_frames_ = missed_frames_ = bridged_frames_ = 0;
    if (++empty_frames_ >= options_.frames_to_release) armed_ = true;
    return std::nullopt;
  }
  empty_frames_ = 0;
  if (sighting != candidate_) {
    candidate_ = sighting;
    candidate_frames_ = bridged_frames_ = 0;
  } else {
    bridged_frames_ += missed_frames_;  // lost between two sightings of the same hand
  }
  missed_frames_ = 0;
  ++candidate_frames_;
  // One sighting alone never makes a command, however many lost frames follow it.
  const int held = candidate_frames_ >= 2 ? candidate_frames_ + bridged_frames_ : 1;
  if (!armed_ || held < options_.frames_to_accept) return std::nullopt;
  armed_ = false;  // one command per placement of the hand
  return Decode(sighting);
}

}  // namespace omniguide::vision
