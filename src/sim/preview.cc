#include "omniguide/sim/preview.h"

#include "omniguide/sim/renderer.h"

namespace omniguide::sim {
namespace {

Obstacle Box(double x, double y, double length, double width, double height, Colour colour) {
  Obstacle box;
  box.type = ObstacleType::kBox;
  box.position = {x, y};
  box.size = {length, width, height};
  box.colour = colour;
  return box;
}

Obstacle Post(double x, double y, double radius, double height, Colour colour) {
  Obstacle post;
  post.type = ObstacleType::kCylinder;
  post.position = {x, y};
  post.size = {2 * radius, 2 * radius, height};
  post.colour = colour;
  return post;
}

}  // namespace

World StandardPreviewWorld() {
  World world;
  world.name = "design preview";
  world.route.centerline = {{-15.0, 0.5}, {25.0, 0.5}};
  world.route.width = 3.0;
  world.route.start_curb_distance = 1.0;
  world.curb.surface = {{58 / 255.0f, 72 / 255.0f, 196 / 255.0f}, 0.1f, 0.0f};  // red (BGR)
  world.follower.enabled = false;
  world.noise.image_sigma = 0.0;
  // BGR reflectances.
  world.obstacles = {Box(3.0, 0.6, 0.5, 0.5, 0.8, {0.75f, 0.35f, 0.15f}),  // blue, ahead-left
                     Box(-2.5, 0.8, 0.6, 0.4, 0.6, {0.2f, 0.7f, 0.25f}),   // green, behind
                     Post(1.5, -0.7, 0.08, 1.0, {0.1f, 0.55f, 0.95f}),     // orange, right
                     Post(0.0, 1.6, 0.06, 1.2, {0.8f, 0.8f, 0.2f}),        // teal, left
                     Box(6.0, -0.3, 0.4, 0.4, 0.4, {0.6f, 0.2f, 0.6f})};   // purple, far
  return world;
}

PreviewImages RenderDesignPreview(const optics::TwoMirrorCamera& camera, const World& world) {
  const Scene scene(world);
  FrameState frame;
  frame.dynamic.T_world_base = Pose2{};
  frame.dynamic.robot_body = Scene::RobotBody(frame.dynamic.T_world_base);
  RenderOptions options;
  options.noise = false;
  PreviewImages images;
  images.perspective = Renderer(camera, scene, RenderView::kPerspective).Render(frame, options);
  images.mirror1 = Renderer(camera, scene, RenderView::kMirror1Alone).Render(frame, options);
  images.mirror2 = Renderer(camera, scene, RenderView::kMirror2Alone).Render(frame, options);
  images.composite = Renderer(camera, scene, RenderView::kComposite).Render(frame, options);
  return images;
}

}  // namespace omniguide::sim
