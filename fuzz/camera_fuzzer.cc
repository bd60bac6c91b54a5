// camera.yaml: parsed and validated; a camera the reader accepts must then project, back-
// project and triangulate without faulting (what every later stage asks of it).
#include "fuzz/fuzz_support.h"
#include "omniguide/optics/camera_io.h"

using namespace omniguide;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Expected<optics::TwoMirrorCamera> camera =
      optics::ParseCameraYaml(fuzz::AsText(data, size), "fuzz.yaml");
  if (!camera) return 0;
  const Eigen::Vector3d point(1.0, 0.5, -0.3);
  std::optional<Eigen::Vector2d> pixels[2];
  int k = 0;
  for (const optics::MirrorId id : {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2}) {
    pixels[k] = camera->Project(point, id);
    if (pixels[k]) (void)camera->BackProject(*pixels[k], id);
    ++k;
  }
  if (pixels[0] && pixels[1]) (void)camera->Triangulate(*pixels[0], *pixels[1], 0.5);
  return 0;
}
