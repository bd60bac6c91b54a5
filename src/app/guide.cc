#include "app/guide.h"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "app/guide_report.h"
#include "app/guide_truth.h"
#include "app/soak.h"
#include "app/verbs.h"
#include "omniguide/app/mission_setup.h"
#include "omniguide/core/text_io.h"
#include "omniguide/mission/guide.h"
#include "omniguide/mission/guide_setup.h"
#include "omniguide/nav/path_map.h"
#include "omniguide/sim/simulator.h"

namespace omniguide::app {
namespace {

// Whether two world files are the same file (or, failing that, have the same name).
bool SameWorldFile(const std::string& a, const std::string& b) {
  std::error_code ec1, ec2;
  const auto ca = std::filesystem::weakly_canonical(a, ec1);
  const auto cb = std::filesystem::weakly_canonical(b, ec2);
  if (!ec1 && !ec2 && ca == cb) return true;
  return std::filesystem::path(a).filename() == std::filesystem::path(b).filename();
}

// The map, checked: planned, and warnings where it was taught with another camera or world.
Expected<nav::PathMap> LoadGuideMap(const GuideArgs& args, const MissionInputs& inputs,
                                    std::ostream& err) {
  // A map that cannot be read is bad input to this verb, whatever the reason (exit 2).
  Expected<nav::PathMap> map = nav::LoadMap(args.map_path);
  if (!map) return Error::InvalidInput(map.error().message);
  if (Status s = mission::CheckGuideMap(*map, args.map_path); !s) return s.error();
  for (const std::string& warning :
       mission::GuideMapWarnings(*map, args.map_path, inputs.camera_yaml, inputs.camera_path)) {
    err << "omniguide: warning: " << warning << "\n";
  }
  if (!map->world.empty() && !SameWorldFile(map->world, args.world_path)) {
    err << "omniguide: warning: " << args.map_path << " was taught in " << map->world
        << ", guiding in " << args.world_path << "\n";
  }
  return map;
}

// One line of progress a second on a terminal.
class GuideProgress {
 public:
  GuideProgress(bool show, std::size_t segments, std::ostream& err)
      : show_(show), segments_(segments), err_(err) {}
  void Cycle(const mission::GuideCycle& r) {
    if (!show_ || r.time < next_) return;
    err_ << fmt::format(
                "\r  t {:6.1f} s  {:6.1f} m  {:<8} segment {:3}/{}  gap {:4.2f} m {:<8} "
                "{:4.2f} m/s   ",
                r.time, r.odometry.distance, ToString(r.mode), r.segment + 1, segments_,
                r.sync.gap.value_or(0.0), nav::ToString(r.sync.region), r.odometry.velocity.linear)
         << std::flush;
    next_ = r.time + 1.0;
  }
  void Done() {
    if (show_) err_ << "\n";
  }

 private:
  bool show_;
  std::size_t segments_;
  std::ostream& err_;
  double next_ = 0.0;
};

}  // namespace

int RunGuide(const GuideArgs& args, std::ostream& out, std::ostream& err) {
  const auto wall_start = std::chrono::steady_clock::now();
  Expected<MissionInputs> inputs = LoadMissionInputs(args.world_path, args.camera_path,
                                                     args.odometer_data, args.calibration_path);
  if (!inputs) return FailMission(err, inputs.error());
  Expected<nav::PathMap> loaded = LoadGuideMap(args, *inputs, err);
  if (!loaded) return FailMission(err, loaded.error());
  const nav::PathMap& map = *loaded;
  if (Status s = MakeDirectory(args.figures); !s) return FailMission(err, s.error());
  const sim::World& world = inputs->world;
  const std::uint64_t seed = args.seed ? *args.seed : map.seed.value_or(world.seed) + 100;

  sim::SimulatorOptions sim_options;
  sim_options.render.threads = args.threads;
  sim_options.render_requested_pixels = !args.whole_frames;
  sim_options.guided_person = true;
  sim_options.start_pose = args.start_offset;
  sim_options.sonar.front_polling = robot::GuideFrontPolling();
  Expected<std::unique_ptr<sim::Simulator>> created =
      sim::Simulator::Create(world, inputs->camera, sim_options, seed);
  if (!created) return FailMission(err, created.error());
  sim::Simulator& sim = **created;

  // A real robot is told the sidewalk's width (the map has none); here the world gives it.
  mission::GuideOptions options = mission::GuideOptionsForMap(map, world.route.width);
  options.timing.max_time = args.max_time;
  mission::GuideMission mission(sim.camera(), sim.drive(), sim.sonar(), sim.clock(),
                                inputs->perception_camera, inputs->odometer.model, map, options);
  GuideRecorder recorder(sim, world, map, !args.trace.empty());
  GuideProgress progress(args.progress && isatty(STDERR_FILENO), map.planned.size() - 1, err);
  const auto observe = [&](const mission::GuideCycle& r) {
    recorder.ObserveCycle(r);
    progress.Cycle(r);
  };
  const auto advance = [&](double dt) {
    const int steps = std::max(1, static_cast<int>(std::lround(dt / sim_options.time_step)));
    for (int k = 0; k < steps; ++k) {
      sim.Step();
      recorder.ObserveStep();
    }
  };
  Expected<mission::GuideResult> guided = mission.Run(advance, observe);
  progress.Done();
  if (!guided) return FailMission(err, guided.error());
  const mission::GuideResult& result = *guided;
  const GuideTruth truth = recorder.Finish();
  if (!args.trace.empty()) {
    if (Status s = WriteFileAtomically(args.trace, truth.trace); !s) {
      return FailMission(err, s.error());
    }
  }
  GuideRunInfo info{
      args.world_path, args.map_path, seed,
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count()};
  if (!args.figures.empty()) {
    if (Status s = WriteGuideFigures(args.figures, map, world, recorder.route(), truth, result,
                                     options.sync);
        !s) {
      return FailMission(err, s.error());
    }
  }
  const Json summary = GuideSummaryJson(info, world, recorder.route(), truth, result);
  const std::string text =
      args.json ? std::string() : GuideSummaryText(info, world, recorder.route(), truth, result);
  if (Status s = EmitSummary(summary, {args.summary_out, args.json}, text, result.log, out, err);
      !s) {
    return FailMission(err, s.error());
  }
  return result.completed ? 0 : 1;
}

void AddGuideVerb(CLI::App& app, const Streams& io, Verbs& verbs) {
  struct Flags {
    GuideArgs guide;
    std::uint64_t seed = 0;
    std::string start_offset;
    int laps = 1;
  };
  auto args = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "guide",
      "Guide a person along a taught route on the simulator: speed sync from the rear sonars "
      "(Alg. 6.1), route following on map.json (Alg. 6.2) with the curb as lateral reference "
      "(thesis Ch. 6)");
  cmd->add_option("--world", args->guide.world_path, "world.yaml (its guided_person)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--map", args->guide.map_path, "map.json written by `omniguide learn`")
      ->required();
  cmd->add_option("--camera", args->guide.camera_path, "camera.yaml (default: shipped)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--odometer-data", args->guide.odometer_data,
                  "odometer deviations CSV (default: data/thesis/odometer_table_4_1.csv)")
      ->check(CLI::ExistingFile);
  CLI::Option* seed = cmd->add_option(
      "--seed", args->seed, "noise seed (default: the map's teach seed + 100, a different run)");
  cmd->add_option("--calibration", args->guide.calibration_path,
                  "calibration.yaml from `omniguide calibrate-camera --method model`: the "
                  "software uses the calibrated camera instead of the design")
      ->check(CLI::ExistingFile);
  cmd->add_option("--figures", args->guide.figures,
                  "directory for guide_path.png, guide_gap.png, guide_speed.png");
  cmd->add_option("--trace", args->guide.trace,
                  "CSV of every cycle: estimate, truth, lateral error, gap, region, "
                  "command, speeds, the person");
  cmd->add_option("--start-offset", args->start_offset,
                  "DX,DY,YAW_DEG: start this far off the taught start (m, m, degrees in "
                  "the start's frame; within 0.2 m and 5 deg is what a user manages)");
  cmd->add_option("--max-time", args->guide.max_time, "give up after this many s simulated")
      ->capture_default_str();
  cmd->add_option("--threads", args->guide.threads, "render threads")->capture_default_str();
  cmd->add_flag("--whole-frames", args->guide.whole_frames, kWholeFramesHelp);
  cmd->add_option("--laps", args->laps,
                  "soak: guide this many laps back to back in one process (a fresh simulator "
                  "and the next seed each) and report resident memory and time per cycle per "
                  "lap; figures, trace and summary are the last lap's")
      ->capture_default_str();
  cmd->add_flag("--json", args->guide.json,
                "print the summary as JSON (completed, reason, distance_m, "
                "arrival_error_m, lateral_error_rms_m, lateral_error_p95_m, "
                "blind_lateral_error_max_m, left_sidewalk, curb_contacts, "
                "min_curb_clearance_m, gap_middle_fraction, gap_max_m, "
                "stop_reaction_max_s, person_lost_events, wall_s, sim_s, ...)");
  verbs.push_back({cmd, [args, seed, io] {
                     GuideArgs& guide = args->guide;
                     if (seed->count() > 0) guide.seed = args->seed;
                     if (!(guide.max_time > 0.0))
                       return Fail(io, Error::InvalidInput("--max-time must be > 0 s"));
                     if (!args->start_offset.empty()) {
                       Expected<Pose2> offset = ParsePose(args->start_offset, "--start-offset");
                       if (!offset) return Fail(io, offset.error());
                       guide.start_offset = *offset;
                     }
                     if (args->laps < 1 || args->laps > 1000) {
                       return Fail(io, Error::InvalidInput("--laps must be 1-1000"));
                     }
                     if (args->laps > 1) return RunGuideLaps(guide, args->laps, io.out, io.err);
                     return RunGuide(guide, io.out, io.err);
                   }});
}

}  // namespace omniguide::app
