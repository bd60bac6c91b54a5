#include "app/demo.h"

#include <filesystem>

#include "app/guide.h"
#include "app/learn.h"
#include "app/mission_setup.h"

namespace omniguide::app {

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
  guide.progress = args.progress;
  guide.json = args.json;
  err << "demo: 2/2 guiding a person along the map just taught (another noise seed)\n";
  const int code = RunGuide(guide, out, err);
  err << "demo: map, summaries and figures in " << args.out << "\n";
  return code;
}

}  // namespace omniguide::app
