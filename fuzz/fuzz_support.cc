#include "fuzz/fuzz_support.h"

#include <cstdio>
#include <cstdlib>
#include <map>

#include "omniguide/optics/camera_io.h"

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
  optics::TwoMirrorCameraConfig config = shipped->config();
  config.width /= scale_down;
  config.height /= scale_down;
  config.focal_length_px /= scale_down;
  // Pixel centres: (u + 0.5) / s − 0.5.
  config.principal_point = (config.principal_point.array() + 0.5) / scale_down - 0.5;
  config.as_built.principal_point_offset /= scale_down;
  return cameras.emplace(scale_down, *optics::TwoMirrorCamera::Create(config)).first->second;
}

}  // namespace omniguide::fuzz
