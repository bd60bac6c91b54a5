#include "fuzz/fuzz_support.h"

#include <cstdio>
#include <cstdlib>
#include <map>

#include "omniguide/optics/camera_io.h"
#include "testing/test_support.h"

namespace omniguide::fuzz {

std::string SourceDir() { return OMNIGUIDE_SOURCE_DIR; }

const optics::TwoMirrorCamera& ShippedCamera(int scale_down) {
  static std::map<int, optics::TwoMirrorCamera> cameras;
  if (auto found = cameras.find(scale_down); found != cameras.end()) return found->second;
  const std::string path = SourceDir() + "/config/thesis_camera.yaml";
  Expected<optics::TwoMirrorCamera> shipped = optics::LoadCameraYaml(path);
  if (!shipped) {
    std::fprintf(stderr, "fuzz: %s\n", shipped.error().message.c_str());
    std::abort();
  }
  const optics::TwoMirrorCameraConfig config = testing::ScaledDown(shipped->config(), scale_down);
  return cameras.emplace(scale_down, *optics::TwoMirrorCamera::Create(config)).first->second;
}

}  // namespace omniguide::fuzz
