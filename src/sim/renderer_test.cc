#include "omniguide/sim/renderer.h"

#include <gtest/gtest.h>

#include <bit>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "omniguide/core/hash.h"
#include "omniguide/core/units.h"
#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"
#include "testing/perception_rig.h"
#include "testing/test_support.h"

namespace omniguide::sim {
namespace {

World StraightWorld() {
  return *LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
}
optics::TwoMirrorCamera ShippedCamera() {
  return *optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
}

// A noise-free frame at `pose`, nobody else in the scene.
cv::Mat RenderStill(const optics::TwoMirrorCamera& camera, const Scene& scene, const Pose2& pose) {
  FrameState frame;
  frame.dynamic.T_world_base = pose;
  frame.dynamic.robot_body = Scene::RobotBody(pose);
  RenderOptions options;
  options.noise = false;
  return Renderer(camera, scene).Render(frame, options);
}

// Renders markers on a ring around the robot and returns the worst distance (px) between a
// marker blob's centroid and where `camera` projects the marker; `design_offset` gets the
// worst distance between that projection and the design's (0 for the design itself).
double WorstMarkerCentroidError(const optics::TwoMirrorCamera& camera, double* design_offset) {
  const optics::TwoMirrorCamera design = camera.Nominal();
  *design_offset = 0.0;
  World world = StraightWorld();
  world.follower.enabled = false;
  world.noise.image_sigma = 0.0;
  // Markers on a ring of directions around the robot, in the band both mirrors see, away
  // from the mirrors' image edges so that no blob is clipped.
  const Pose2 pose{2.0, 0.0, DegToRad(15.0)};
  const Pose3 T_world_cam = ToPose3(pose) * camera.T_base_cam();
  const auto [elevation_min, elevation_max] =
      camera.visible_elevation_range(optics::MirrorId::kMirror1);
  struct Expected2 {
    Eigen::Vector2d pixel[2];
  };
  std::vector<Expected2> expected;
  const double radius = 0.015;
  for (int k = 0; k < 72 && world.markers.size() < 30; ++k) {
    const double azimuth = DegToRad(5.0 * k);
    const double elevation =
        elevation_min + (0.25 + 0.5 * ((k * 7) % 10) / 10.0) * (elevation_max - elevation_min);
    const double range = 1.2 + 0.1 * (k % 5);
    const Eigen::Vector3d p_ccs =
        range * Eigen::Vector3d(std::cos(elevation) * std::sin(azimuth),
                                std::cos(elevation) * std::cos(azimuth), std::sin(elevation));
    const Eigen::Vector3d p_world = T_world_cam * p_ccs;
    if (p_world.z() < radius + 0.02 || p_world.z() > 2.0) continue;
    const std::optional<Eigen::Vector2d> q1 = camera.Project(p_ccs, optics::MirrorId::kMirror1);
    const std::optional<Eigen::Vector2d> q2 = camera.Project(p_ccs, optics::MirrorId::kMirror2);
    if (!q1 || !q2) continue;
    const double r1 = (*q1 - camera.principal_point()).norm(),
                 r2 = (*q2 - camera.principal_point()).norm();
    const double rim1 = camera.rim_image_radius_px(optics::MirrorId::kMirror1);
    const double rim2 = camera.rim_image_radius_px(optics::MirrorId::kMirror2);
    if (r1 < rim2 + 20 || r1 > rim1 - 20 || r2 > rim2 - 15) continue;
    *design_offset = std::max(
        {*design_offset, (design.ProjectClosedForm(p_ccs, optics::MirrorId::kMirror1) - *q1).norm(),
         (design.ProjectClosedForm(p_ccs, optics::MirrorId::kMirror2) - *q2).norm()});
    world.markers.push_back({p_world, radius, Colour(1.0f, 1.0f, 1.0f)});
    expected.push_back({{*q1, *q2}});
  }
  EXPECT_GE(world.markers.size(), 20u);

  const Scene scene(world);
  const cv::Mat image = RenderStill(camera, scene, pose);
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);

  double worst = 0.0;
  for (const Expected2& e : expected) {
    for (int m = 0; m < 2; ++m) {
      // Window: a few marker radii around the projection; weighted centroid of saturated pixels.
      const int half = 14;
      const cv::Rect window(static_cast<int>(e.pixel[m].x()) - half,
                            static_cast<int>(e.pixel[m].y()) - half, 2 * half + 1, 2 * half + 1);
      double sum = 0, su = 0, sv = 0;
      for (int v = window.y; v < window.y + window.height; ++v) {
        for (int u = window.x; u < window.x + window.width; ++u) {
          const double w = grey.at<uchar>(v, u) >= 250 ? 1.0 : 0.0;
          sum += w;
          su += w * u;
          sv += w * v;
        }
      }
      EXPECT_GT(sum, 3.0) << "marker not found near " << e.pixel[m].transpose();
      if (!(sum > 3.0)) return 1e9;
      const Eigen::Vector2d centroid(su / sum, sv / sum);
      worst = std::max(worst, (centroid - e.pixel[m]).norm());
    }
  }
  return worst;
}

TEST(RendererTest, MarkersRenderWhereTheCameraModelProjectsThem) {
  double design_offset = 0.0;
  const double worst = WorstMarkerCentroidError(ShippedCamera(), &design_offset);
  RecordProperty("worst_centroid_px", std::to_string(worst));
  EXPECT_LT(worst, 0.3);
  EXPECT_EQ(design_offset, 0.0);
}

TEST(RendererTest, AsBuiltCameraRendersWhereItsExactModelProjects) {
  // The as-built camera's image follows its own exact model, not the design's: the markers
  // land pixels away from where the design puts them and within 0.3 px of the exact model.
  optics::TwoMirrorCameraConfig config = ShippedCamera().config();
  config.as_built = testing::AsBuiltThesisConfig().as_built;
  double design_offset = 0.0;
  const double worst =
      WorstMarkerCentroidError(*optics::TwoMirrorCamera::Create(config), &design_offset);
  RecordProperty("worst_centroid_px", std::to_string(worst));
  RecordProperty("design_offset_px", std::to_string(design_offset));
  EXPECT_LT(worst, 0.3);
  EXPECT_GT(design_offset, 5.0);
}

TEST(RendererTest, DeterministicPerSeedAndIndependentOfThreads) {
  const optics::TwoMirrorCamera camera = ShippedCamera();
  const World world = *LoadWorldYaml(testing::SourcePath("config/worlds/campus_loop.yaml"));
  const auto render = [&](std::uint64_t seed, int threads) {
    SimulatorOptions options;
    options.render.threads = threads;
    const std::unique_ptr<Simulator> sim =
        std::move(*Simulator::Create(world, camera, options, seed));
    return sim->RenderAt({5.0, 0.1, 0.05}, 32.0, options.render);
  };
  const cv::Mat a = render(7, 2), b = render(7, 2), c = render(7, 1), d = render(8, 2);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a, c, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, d, cv::NORM_L1), 0.0);
  // Only the noise differs between seeds: a few levels, not the scene.
  EXPECT_LT(cv::norm(a, d, cv::NORM_L1) / a.total(), 10.0);
}

// The shipped camera, on a smaller sensor under the sanitizers (the same code paths).
optics::TwoMirrorCamera TestCamera() {
  return testing::PerceptionRig("straight_short").render_camera();
}

TEST(RendererTest, SelectedPixelsRenderExactlyAsInTheWholeFramePerSeed) {
  const optics::TwoMirrorCamera camera = TestCamera();
  World world = *LoadWorldYaml(testing::SourcePath("config/worlds/obstacles.yaml"));
  const Scene scene(world);
  const Renderer renderer(camera, scene);
  const cv::Size size(camera.config().width, camera.config().height);
  // A sparse random selection plus a solid block across both mirrors and the rims.
  cv::Mat mask(size, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(mask, cv::RNG::UNIFORM, 0, 10);
  mask = mask == 0;
  mask(cv::Rect(size.width / 2 - 200, size.height / 2 - 40, 400, 80)).setTo(255);
  const Renderer::Selection selection = renderer.Select(mask);
  const Renderer::Selection none = renderer.Select(cv::Mat::zeros(size, CV_8UC1));
  EXPECT_GT(selection.rays.size(), renderer.ray_count() / 20);
  EXPECT_LT(selection.rays.size(), renderer.ray_count() / 4);
  EXPECT_TRUE(none.rays.empty());
  EXPECT_TRUE(renderer.Select(cv::Mat()).rays.empty());
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    FrameState frame;
    frame.time = 12.0 + seed;
    frame.noise_key = HashMix(seed);
    frame.dynamic.T_world_base = {3.0 + seed, 0.05, 0.02 * seed};
    frame.dynamic.robot_body = Scene::RobotBody(frame.dynamic.T_world_base);
    RenderOptions options;
    options.threads = static_cast<int>(seed % 2) + 1;
    const cv::Mat whole = renderer.Render(frame, options);
    const cv::Mat part = renderer.Render(frame, options, &selection);
    const cv::Mat constant = renderer.Render(frame, options, &none);
    cv::Mat whole_in, part_in, part_out, constant_out;
    whole.copyTo(whole_in, mask);
    part.copyTo(part_in, mask);
    part.copyTo(part_out, ~mask);
    constant.copyTo(constant_out, ~mask);
    EXPECT_EQ(cv::norm(whole_in, part_in, cv::NORM_INF), 0.0) << "seed " << seed;
    // Outside the selection nothing is traced: the constant background.
    EXPECT_EQ(cv::norm(part_out, constant_out, cv::NORM_INF), 0.0) << "seed " << seed;
    EXPECT_GT(cv::norm(whole, part, cv::NORM_L1), 0.0);
  }
}

TEST(RendererTest, CullingByAzimuthLeavesTheImageAsItWas) {
  const optics::TwoMirrorCamera camera = TestCamera();
  World world = *LoadWorldYaml(testing::SourcePath("config/worlds/obstacles.yaml"));
  // Solids all around, near and far, some nearer than the mirrors' spread allows culling.
  for (int k = 0; k < 24; ++k) {
    Obstacle o;
    o.type = k % 2 ? ObstacleType::kCylinder : ObstacleType::kBox;
    const double azimuth = DegToRad(15.0 * k), range = 0.6 + 0.35 * (k % 7);
    o.position = {4.0 + range * std::cos(azimuth), range * std::sin(azimuth)};
    o.size = {0.2 + 0.02 * k, 0.3, 0.4 + 0.05 * (k % 5)};
    o.yaw = 0.1 * k;
    o.colour = {0.2f + 0.02f * k, 0.5f, 0.3f};
    world.obstacles.push_back(o);
  }
  const std::unique_ptr<Simulator> sim = std::move(*Simulator::Create(world, camera));
  const Scene& scene = sim->scene();
  const Renderer renderer(camera, scene);
  for (const double yaw : {0.0, 0.7, -2.4}) {
    FrameState frame;
    frame.time = 3.0;
    frame.noise_key = 11;
    frame.dynamic = sim->DynamicAt({4.0, 0.0, yaw}, 3.0, 0.0);
    frame.dynamic.hand.push_back({Eigen::Vector3f(4.1f, 0.05f, 0.9f), 0.04f});
    RenderOptions culled, everything;
    everything.cull = false;
    const cv::Mat a = renderer.Render(frame, culled), b = renderer.Render(frame, everything);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "yaw " << yaw;
  }
  // The cull does skip: most sectors leave out a solid 2 m away.
  DynamicState dynamic = sim->DynamicAt({4.0, 0.0, 0.0}, 3.0, 0.0);
  const AzimuthCull cull = scene.CullByAzimuth(dynamic, {4.0, 0.0}, 0.0, 0.05);
  int without_first = 0;
  for (int s = 0; s < AzimuthCull::kSectors; ++s) without_first += (cull.masks[s] & 1u) == 0;
  EXPECT_GT(without_first, AzimuthCull::kSectors / 2);
  EXPECT_EQ(cull.masks[AzimuthCull::kSectors], ~std::uint64_t{0});
  // And by reach: a ray that comes down near the robot can meet its body and the solids
  // around it, one that runs on farther more of them, one that runs far all of them.
  const std::size_t body_bit = scene.BodyBit(dynamic);
  const std::uint64_t body = std::uint64_t{1} << body_bit;
  const std::uint64_t all = (body << 2) - 1;  // up to the hand's bit
  EXPECT_EQ(cull.ReachableWithin(-1.0f), 0u);
  EXPECT_EQ(cull.ReachableWithin(0.0f) & body, body);
  const int near = std::popcount(cull.ReachableWithin(0.5f)),
            farther = std::popcount(cull.ReachableWithin(2.0f));
  EXPECT_LT(near, farther);
  EXPECT_LT(farther, std::popcount(all));
  EXPECT_EQ(cull.ReachableWithin(1e4f), all);
}

// The rays know where they meet the robot's own body (worked out once, in the base frame), but
// a frame may put the body elsewhere (the calibration rig's: the camera on a stand, the robot
// away): then no pixel may show it, with culling or without.
TEST(RendererTest, ABodyElsewhereIsNotDrawnUnderTheCamera) {
  const optics::TwoMirrorCamera camera = ShippedCamera();
  const Scene scene(StraightWorld());
  const Renderer renderer(camera, scene);
  FrameState at_robot;
  at_robot.dynamic.T_world_base = {1.0, 0.0, 0.3};
  at_robot.dynamic.robot_body = Scene::RobotBody(at_robot.dynamic.T_world_base);
  FrameState elsewhere = at_robot;
  // Beyond the horizon, in the direction of one azimuth sector of the camera's.
  elsewhere.dynamic.robot_body = Scene::RobotBody(Pose2{1e4, 1e4, 0.0});
  RenderOptions culled, everything;
  culled.noise = everything.noise = false;
  everything.cull = false;
  const cv::Mat with_body = renderer.Render(at_robot, culled);
  const cv::Mat away = renderer.Render(elsewhere, culled);
  const cv::Mat away_unculled = renderer.Render(elsewhere, everything);
  EXPECT_EQ(cv::norm(away, away_unculled, cv::NORM_INF), 0.0);
  // The body does show under the camera when it is there: many pixels differ.
  cv::Mat differ;
  cv::compare(with_body, away, differ, cv::CMP_NE);
  cv::Mat any;
  cv::reduce(differ.reshape(1, differ.rows * differ.cols), any, 1, cv::REDUCE_MAX);
  EXPECT_GT(cv::countNonZero(any), 10000) << "the body should cover many pixels when there";
}

TEST(RendererTest, LightingAndExposureScaleTheImage) {
  const optics::TwoMirrorCamera camera = ShippedCamera();
  const World world = *LoadWorldYaml(testing::SourcePath("config/worlds/campus_loop.yaml"));
  SimulatorOptions options;
  const std::unique_ptr<Simulator> sim = std::move(*Simulator::Create(world, camera, options));
  const cv::Mat clear = sim->RenderAt({0, 0, 0}, 10.0, options.render);
  const cv::Mat cloudy = sim->RenderAt({0, 0, 0}, 38.0, options.render);  // cloud gain 0.45
  RenderOptions brighter = options.render;
  brighter.exposure = 1.5;
  const cv::Mat exposed = sim->RenderAt({0, 0, 0}, 10.0, brighter);
  EXPECT_LT(cv::mean(cloudy)[1], 0.85 * cv::mean(clear)[1]);
  EXPECT_GT(cv::mean(exposed)[1], 1.2 * cv::mean(clear)[1]);
  EXPECT_NEAR(SunGainAt(world.lighting, 38.0), 0.45, 1e-9);
  EXPECT_NEAR(SunGainAt(world.lighting, 10.0), 1.0, 1e-12);
}

TEST(RendererTest, TheCameraSeesTheCurbWhereTheSceneHasIt) {
  // Ground truth by ray: the scene classifies the hit of a pixel's ray as curb where the
  // rendered colour is the curb's.
  const optics::TwoMirrorCamera camera = ShippedCamera();
  World world = StraightWorld();
  world.noise.image_sigma = 0.0;
  const Scene scene(world);
  const Pose2 pose{3.0, 0.0, 0.0};
  const Pose3 T_world_cam = ToPose3(pose) * camera.T_base_cam();
  // The curb's sidewalk edge is 1 m to the right: y = −1 at x = 4.5 (1.5 m ahead, stereo).
  const Eigen::Vector3d top_world(4.5, -1.0 - 0.5 * world.curb.width, world.curb.height);
  const Eigen::Vector3d p_ccs = T_world_cam.inverse() * top_world;
  const Eigen::Vector2d pixel = *camera.Project(p_ccs, optics::MirrorId::kMirror1);
  const cv::Mat image = RenderStill(camera, scene, pose);
  const cv::Vec3b colour = image.at<cv::Vec3b>(static_cast<int>(std::lround(pixel.y())),
                                               static_cast<int>(std::lround(pixel.x())));
  EXPECT_GT(colour[2], colour[1] + 40) << "expected the red curb, got BGR " << colour;
}

}  // namespace
}  // namespace omniguide::sim
