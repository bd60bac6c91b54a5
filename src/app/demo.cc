#include "app/demo.h"

#include <algorithm>
#include <filesystem>
#include <tuple>
#include <vector>

#include "app/guide.h"
#include "app/learn.h"
#include "app/verbs.h"
#include "omniguide/app/mission_setup.h"
#include "omniguide/core/text_io.h"
#include "omniguide/nav/path_map.h"
#include "omniguide/report/html_report.h"

namespace omniguide::app {
namespace {

/// The PNGs of a figure directory, sorted by name (none if it is missing).
std::vector<std::filesystem::path> Figures(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> figures;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    if (entry.is_regular_file() && entry.path().extension() == ".png") {
      figures.push_back(entry.path());
    }
  }
  std::sort(figures.begin(), figures.end());
  return figures;
}

/// report.html from what the two phases wrote into `dir` (a phase that wrote no summary is
/// left out).
Status WriteDemoReport(const DemoArgs& args, const std::filesystem::path& dir) {
  report::ReportInputs inputs;
  inputs.command = "omniguide demo --world " + args.world_path + " --out " + args.out +
                   (args.seed ? " --seed " + std::to_string(*args.seed) : "");
  inputs.world_path = args.world_path;
  OMNIGUIDE_ASSIGN_OR_RETURN(inputs.world_yaml, ReadFile(args.world_path));
  OMNIGUIDE_ASSIGN_OR_RETURN(const nav::PathMap map, nav::LoadMap(dir / "map.json"));
  inputs.camera_path = "config/thesis_camera.yaml (shipped)";
  inputs.camera_yaml = map.camera_yaml;
  for (const auto& [title, summary, figures] :
       {std::tuple{"Teach: learning the route (thesis Ch. 5)", "teach_summary.json", "teach"},
        std::tuple{"Guide: leading a person along it (thesis Ch. 6)", "guide_summary.json",
                   "guide"}}) {
    if (!std::filesystem::exists(dir / summary)) continue;
    report::ReportPhase phase;
    phase.title = title;
    OMNIGUIDE_ASSIGN_OR_RETURN(phase.summary_json, ReadFile(dir / summary));
    phase.figures = Figures(dir / figures);
    inputs.phases.push_back(std::move(phase));
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(const std::string html, report::RenderHtmlReport(inputs));
  return WriteFileAtomically(dir / "report.html", html);
}

}  // namespace

int RunDemo(const DemoArgs& args, std::ostream& out, std::ostream& err) {
  if (args.out.empty()) {
    err << "omniguide: error: --out DIR is required\n";
    return 2;
  }
  if (Status s = MakeDirectory(args.out); !s) {
    err << "omniguide: error: " << s.error().message << "\n";
    return 1;
  }
  const std::filesystem::path dir(args.out);
  LearnArgs learn;
  learn.world_path = args.world_path;
  learn.seed = args.seed;
  learn.out = (dir / "map.json").string();
  learn.figures = (dir / "teach").string();
  learn.summary_out = (dir / "teach_summary.json").string();
  learn.threads = args.threads;
  learn.whole_frames = args.whole_frames;
  learn.progress = args.progress;
  learn.json = args.json;
  err << "demo: 1/2 teaching the route on " << args.world_path << "\n";
  if (const int code = RunLearn(learn, out, err); code != 0) return code;

  GuideArgs guide;
  guide.world_path = args.world_path;
  guide.map_path = learn.out;
  guide.figures = (dir / "guide").string();
  guide.summary_out = (dir / "guide_summary.json").string();
  guide.threads = args.threads;
  guide.whole_frames = args.whole_frames;
  guide.progress = args.progress;
  guide.json = args.json;
  err << "demo: 2/2 guiding a person along the map just taught (another noise seed)\n";
  const int code = RunGuide(guide, out, err);
  // The report also when the guide run stopped: why it stopped is what the reader needs.
  if (Status s = WriteDemoReport(args, dir); !s) {
    err << "omniguide: error: " << s.error().message << "\n";
    return code != 0 ? code : 1;
  }
  err << "demo: map, summaries, figures and report.html in " << args.out << "\n";
  return code;
}

void AddDemoVerb(CLI::App& app, const Streams& io, Verbs& verbs) {
  struct Flags {
    DemoArgs demo;
    std::uint64_t seed = 0;
  };
  auto args = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "Teach a route, plan it, then guide a person along it (another noise seed); the map, "
      "both summaries and all figures go into --out");
  cmd->add_option("--world", args->demo.world_path, "world.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->demo.out, "directory to write into")->required();
  CLI::Option* seed =
      cmd->add_option("--seed", args->seed, "the teach run's noise seed (guide: +100)");
  cmd->add_option("--threads", args->demo.threads, "render threads")->capture_default_str();
  cmd->add_flag("--whole-frames", args->demo.whole_frames, kWholeFramesHelp);
  cmd->add_flag("--json", args->demo.json, "print both summaries as JSON");
  verbs.push_back({cmd, [args, seed, io] {
                     if (seed->count() > 0) args->demo.seed = args->seed;
                     return RunDemo(args->demo, io.out, io.err);
                   }});
}

}  // namespace omniguide::app
