#include "replay.h"

#include <fmt/format.h>

#include <deque>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "bag_io.h"
#include "mission_options.h"
#include "omniguide/app/cli_hooks.h"
#include "omniguide/app/mission_setup.h"
#include "omniguide/app/support.h"
#include "omniguide/core/text_io.h"
#include "omniguide/report/map_figure.h"

namespace omniguide::ros_adapter {
namespace {

using nlohmann::json;

// The robot of a recorded run: each call the mission makes is answered with the next recorded
// answer of that call. A call the recording does not have next is a divergence: the first is
// kept, and every later answer is a safe one (no frame, a zero reading) so the mission ends.
class ReplayRobot : public robot::OmniCamera,
                    public robot::DriveBase,
                    public robot::SonarRing,
                    public robot::Clock {
 public:
  ReplayRobot(std::deque<json> calls, const BagFrames& run) : calls_(std::move(calls)), run_(run) {}

  robot::Time Now() const override {
    const json* c = Next("now");
    return c ? c->at("t").get<double>() : last_now_;
  }
  Expected<robot::OmniFrame> Capture() override {
    const json* c = Next("capture");
    if (!c) return Error::Runtime("replay: no recorded capture here");
    if (!c->at("ok").get<bool>()) return Error::Runtime(c->at("error").get<std::string>());
    const auto key =
        std::make_pair(c->at("sec").get<std::uint32_t>(), c->at("nsec").get<std::uint32_t>());
    const auto it = run_.frames.find(key);
    if (it == run_.frames.end()) {
      Diverge("a frame the run used is not in the bag");
      return Error::Runtime("replay: frame missing");
    }
    ++frames_;
    // A copy: the mission may keep or change what it is given.
    return robot::OmniFrame{c->at("stamp").get<double>(), it->second.clone(),
                            c->at("exposure").get<double>(), nullptr};
  }
  double exposure() const override {
    const json* c = Next("exposure");
    return c ? c->at("v").get<double>() : 1.0;
  }
  Status SetExposure(double exposure) override {
    if (!(exposure >= range_.first && exposure <= range_.second)) {
      return Error::InvalidInput("exposure " + std::to_string(exposure) + " outside the range");
    }
    const json* c = Next("set_exposure");
    if (c && c->at("v").get<double>() != exposure) {
      Diverge(
          fmt::format("set exposure {} where the run set {}", exposure, c->at("v").get<double>()));
    }
    return Status::Ok();
  }
  std::pair<double, double> exposure_range() const override { return range_; }
  Status Command(const robot::VelocityCommand&) override { return Status::Ok(); }
  robot::Odometry ReadOdometry() const override {
    robot::Odometry o;
    const json* c = Next("odometry");
    if (!c) {
      o.pose = Pose2{std::nan(""), std::nan(""), std::nan("")};
      o.distance = std::nan("");
      return o;
    }
    const auto number = [&](const char* key) {
      const json& v = c->at(key);
      return v.is_null() ? std::nan("") : v.get<double>();
    };
    o.stamp = number("stamp");
    o.pose = Pose2{number("x"), number("y"), number("yaw")};
    o.distance = number("distance");
    o.velocity.linear = number("v");
    o.velocity.angular = number("w");
    return o;
  }
  const robot::DriveLimits& limits() const override { return limits_; }
  robot::SonarScan Read() override {
    robot::SonarScan scan;
    const json* c = Next("sonar");
    if (!c) return scan;
    for (int k = 0; k < robot::kSonarCount; ++k) {
      const json& r = c->at("ranges").at(k);
      if (!r.is_null()) scan.ranges[k] = r.get<double>();
      scan.stamps[k] = c->at("stamps").at(k).get<double>();
    }
    return scan;
  }

  const std::string& divergence() const { return divergence_; }
  std::size_t left() const { return calls_.size(); }
  int frames() const { return frames_; }

 private:
  const json* Next(const char* kind) const {
    if (!divergence_.empty()) return nullptr;
    if (calls_.empty()) {
      Diverge(fmt::format("the mission asked '{}' after the recording ended", kind));
      return nullptr;
    }
    current_ = std::move(calls_.front());
    calls_.pop_front();
    ++answered_;
    if (current_.at("c").get<std::string>() != kind) {
      Diverge(fmt::format("call {}: the mission asked '{}', the run had '{}'", answered_, kind,
                          current_.at("c").get<std::string>()));
      return nullptr;
    }
    if (current_.at("c") == "now") last_now_ = current_.at("t").get<double>();
    return &current_;
  }
  void Diverge(const std::string& why) const {
    if (divergence_.empty()) divergence_ = why;
  }

  mutable std::deque<json> calls_;
  const BagFrames& run_;
  mutable json current_;
  mutable std::string divergence_;
  mutable double last_now_ = 0.0;
  mutable int answered_ = 0;
  int frames_ = 0;
  robot::DriveLimits limits_;
  std::pair<double, double> range_{0.0, 1e9};  // the live camera checked its own
};

// The last run's start record and its calls from the bag's inputs topic.
Status ReadRun(const ReplayArgs& args, json& start, std::deque<json>& calls) {
  OMNIGUIDE_ASSIGN_OR_RETURN(const std::vector<std::string> inputs_log,
                             ReadBagStrings(args.bag, args.inputs_topic));
  for (const std::string& line : inputs_log) {
    json c = json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (c.is_discarded() || !c.contains("c")) {
      return Error::InvalidInput(args.bag + ": " + args.inputs_topic +
                                 ": not a JSON call record: " + line.substr(0, 80));
    }
    if (c["c"] == "start") {
      start = c;
      calls.clear();  // a run starts here (a bag may hold an earlier one)
      continue;
    }
    if (!start.is_null()) calls.push_back(std::move(c));
  }
  if (start.is_null()) {
    return Error::InvalidInput(args.bag + ": no start record on " + args.inputs_topic +
                               " (recorded after the node started?)");
  }
  return Status::Ok();
}

// The camera (and calibration) the run used, from its start record, through a scratch folder.
Expected<app::RobotInputs> RunInputs(const json& start, const std::string& odometer_data) {
  const std::filesystem::path scratch =
      std::filesystem::temp_directory_path() /
      fmt::format("omniguide_replay_{}", static_cast<long>(::getpid()));
  std::filesystem::create_directories(scratch);
  const auto cleanup = [&] {
    std::error_code ec;
    std::filesystem::remove_all(scratch, ec);
  };
  const std::string camera_file = (scratch / "camera.yaml").string();
  std::string calibration_file;
  if (Status s = WriteFileAtomically(camera_file, start.value("camera_yaml", std::string())); !s) {
    cleanup();
    return s.error();
  }
  if (start.contains("calibration_yaml")) {
    calibration_file = (scratch / "calibration.yaml").string();
    if (Status s =
            WriteFileAtomically(calibration_file, start["calibration_yaml"].get<std::string>());
        !s) {
      cleanup();
      return s.error();
    }
  }
  Expected<app::RobotInputs> inputs =
      app::LoadRobotInputs(camera_file, odometer_data, calibration_file);
  cleanup();
  return inputs;
}

}  // namespace

int RunReplay(const ReplayArgs& args, std::ostream& out, std::ostream& err) {
  const auto fail = [&](const Error& e) { return app::FailMission(err, e); };
  if (args.bag.empty()) return fail(Error::InvalidInput("--bag run.bag is required"));
  if (!std::filesystem::exists(args.bag)) {
    return fail(Error::InvalidInput(args.bag + ": no such bag"));
  }
  // The inputs first, each parsed once: the last run's start record (it names the image
  // topic) and its calls; then only the frames its captures name.
  std::deque<json> calls;
  json start;
  if (Status s = ReadRun(args, start, calls); !s) return fail(s.error());
  std::vector<FrameStamp> wanted;
  for (const json& c : calls) {
    if (c["c"] == "capture" && c.value("ok", false)) {
      wanted.emplace_back(c["sec"].get<std::uint32_t>(), c["nsec"].get<std::uint32_t>());
    }
  }
  Expected<BagFrames> run =
      ReadBagFrames(args.bag, start.value("image_topic", std::string("/camera/image_raw")), wanted);
  if (!run) return fail(run.error());
  Expected<app::RobotInputs> inputs = RunInputs(start, args.odometer_data);
  if (!inputs) return fail(inputs.error());

  ReplayRobot robot(std::move(calls), *run);
  const std::string mode = start.value("mode", std::string());
  const json& p = start["parameters"];
  const auto advance = [](double) {};
  json summary = {{"bag", args.bag}, {"mode", mode}, {"frames_in_bag", run->images_in_bag}};
  if (mode == "teach") {
    if (args.out.empty()) return fail(Error::InvalidInput("--out map.json is required"));
    TeachParameters parameters;
    parameters.start_curb_distance = p.at("start_curb_distance").get<double>();
    // Bags record the side as the teach parameter "curb_on_right".
    parameters.curb_side = p.at("curb_on_right").get<bool>() ? CurbSide::kRight : CurbSide::kLeft;
    parameters.max_time = p.at("max_time").get<double>();
    mission::TeachMission mission(robot, robot, robot, inputs->perception_camera,
                                  inputs->odometer.model, TeachOptionsFor(parameters));
    Expected<mission::TeachResult> taught = mission.Run(parameters.start_curb_distance, advance);
    if (!taught) return fail(taught.error());
    if (!robot.divergence().empty()) {
      return fail(Error::Runtime("replay diverged from the recorded run: " + robot.divergence()));
    }
    mission::TeachResult& result = *taught;
    result.map.camera_yaml = inputs->camera_yaml;
    if (Status s = nav::SaveMap(result.map, args.out); !s) return fail(s.error());
    if (!args.figures.empty()) {
      if (Status s = app::MakeDirectory(args.figures); !s) return fail(s.error());
      for (const auto& [name, nodes] : {std::pair{"map_recorded.png", &result.map.nodes},
                                        std::pair{"map_planned.png", &result.map.planned}}) {
        report::MapFigureOptions fig;
        fig.title = fmt::format("replayed from {}: {} nodes", args.bag, nodes->size());
        const std::string path = (std::filesystem::path(args.figures) / name).string();
        if (Status s = app::support::WriteImage(path, report::RenderMapFigure(*nodes, {}, fig));
            !s) {
          return fail(s.error());
        }
      }
    }
    summary.update({{"completed", result.completed},
                    {"nodes", result.map.nodes.size()},
                    {"planned_nodes", result.map.planned.size()},
                    {"cycles", result.cycles},
                    {"frames_used", robot.frames()},
                    {"calls_left", robot.left()}});
  } else {
    return fail(Error::InvalidInput(args.bag + ": a " + mode +
                                    " run; replay re-runs teach runs (their map)"));
  }
  if (args.json) {
    out << summary.dump(2) << "\n";
  } else {
    out << fmt::format("replayed {} ({} run): {} nodes ({} planned) from {} frames, map {}\n",
                       args.bag, mode, summary["nodes"].get<std::size_t>(),
                       summary["planned_nodes"].get<std::size_t>(), robot.frames(), args.out);
  }
  return 0;
}

void InstallReplay() {
  app::SetReplayHandler([](const app::ReplayRequest& r, std::ostream& out, std::ostream& err) {
    ReplayArgs args;
    args.bag = r.bag;
    args.out = r.out;
    args.figures = r.figures;
    args.odometer_data = r.odometer_data;
    if (!r.inputs_topic.empty()) args.inputs_topic = r.inputs_topic;
    args.json = r.json;
    return RunReplay(args, out, err);
  });
}

}  // namespace omniguide::ros_adapter
