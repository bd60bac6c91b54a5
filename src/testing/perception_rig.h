// A simulated robot on a shipped world for the perception tests: the camera, the simulator,
// calibration at the start pose and ground truth for the curb line (not part of the library).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "omniguide/core/pose.h"
#include "omniguide/core/statistics.h"
#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"
#include "omniguide/sim/world.h"
#include "omniguide/vision/perception.h"
#include "omniguide/vision/pixel_reads.h"
#include "testing/test_support.h"

namespace omniguide::testing {

/// Frames to skip between those a statistical test uses: 1 normally, more under sanitizers.
inline int SampleStride() {
#ifdef OMNIGUIDE_SANITIZED
  return 10;
#else
  return 1;
#endif
}

/// How much smaller the sensor is in the perception tests: 1 normally; under the sanitizers
/// the same scenes on a half-resolution sensor (the code paths are the same, the renders 4×
/// cheaper). The camera model describes either, so nothing else changes.
inline int SanitizerScaleDown() {
#if defined(OMNIGUIDE_SANITIZED) || defined(OMNIGUIDE_TRY_SCALE)
  return 2;
#else
  return 1;
#endif
}

struct CurbPose {
  Pose2 pose;
  double curb_distance = 0.0;  ///< m, truth: axle centre to the curb's sidewalk edge
  double gamma = 0.0;          ///< rad, truth: the curb's direction in the base frame
  bool curb_visible = true;    ///< false on a disguised stretch
};

class PerceptionRig {
 public:
  /// `as_built`: the simulator renders that built camera; the software (camera(), Calibrate)
  /// is given the design until SetSoftwareCamera gives it a calibration.
  explicit PerceptionRig(const std::string& world_name, int camera_scale_down = 1,
                         const optics::AsBuilt& as_built = {})
      : render_camera_(LoadCamera(camera_scale_down * SanitizerScaleDown(), as_built)),
        camera_(render_camera_.Nominal()) {
    world_ = *sim::LoadWorldYaml(SourcePath("config/worlds/" + world_name + ".yaml"));
    world_.follower.enabled = false;
    simulator_ = *sim::Simulator::Create(world_, render_camera_);
  }

  /// The camera the software under test is given.
  const optics::TwoMirrorCamera& camera() const { return camera_; }
  /// The camera that takes the pictures.
  const optics::TwoMirrorCamera& render_camera() const { return render_camera_; }
  void SetSoftwareCamera(const optics::TwoMirrorCamera& camera) { camera_ = camera; }
  const sim::Simulator& simulator() const { return *simulator_; }
  const sim::World& world() const { return world_; }

  /// From now on Render and RenderWithHands trace only the pixels `mark` marks on an empty
  /// mask of the frame's size (a detector's MarkReads): what that detector finds is the same
  /// as on whole frames (the read masks' contract, which PixelRequestsTest pins, and the
  /// selected pixels' equality, which RendererTest pins), at a fraction of the cost. Nothing
  /// marked: whole frames again. Calibrate always renders whole frames.
  void RenderOnly(const std::function<void(cv::Mat&)>& mark) {
    cv::Mat reads =
        vision::EmptyReads(cv::Size(render_camera_.config().width, render_camera_.config().height));
    mark(reads);
    if (vision::ReadCount(reads) == 0) {
      selection_.reset();
    } else {
      selection_ = std::make_unique<sim::Renderer::Selection>(simulator_->Select(reads));
    }
  }

  cv::Mat Render(const Pose2& pose, double gain = 1.0, double exposure = 1.0,
                 double time = 0.0) const {
    return RenderFrame(pose, gain, exposure, time, selection_.get());
  }

  /// A frame with hands on the enclosure at `regions` and extra skin-coloured spheres (world
  /// frame, e.g. a bystander's arm); `noise_key` picks the sensor noise pattern.
  cv::Mat RenderWithHands(const Pose2& pose, const std::vector<sim::HandRegion>& regions,
                          const std::vector<sim::Sphere>& extra, double gain,
                          std::uint64_t noise_key) const {
    if (!renderer_)
      renderer_ = std::make_unique<sim::Renderer>(render_camera_, simulator_->scene());
    sim::FrameState frame;
    frame.noise_key = noise_key;
    frame.dynamic = simulator_->DynamicAt(pose, 0.0, 0.0);
    frame.dynamic.hand.clear();
    const Pose3 T_world_cam = ToPose3(pose) * render_camera_.T_base_cam();
    for (const sim::HandRegion region : regions) {
      for (sim::Sphere sphere : sim::HandSpheresCcs(render_camera_, region)) {
        sphere.centre = (T_world_cam * sphere.centre.cast<double>()).cast<float>();
        frame.dynamic.hand.push_back(sphere);
      }
    }
    for (const sim::Sphere& sphere : extra) frame.dynamic.hand.push_back(sphere);
    sim::RenderOptions options;
    options.gain = gain;
    return renderer_->Render(frame, options, selection_.get());
  }

  /// Calibrates perception at the world's start pose (exposure line by Alg. 5.1 when asked).
  vision::TeachPerception Calibrate(const vision::PerceptionOptions& options = {},
                                    bool with_exposure = false) const {
    const Pose2 start{0.0, 0.0, 0.0};
    std::function<Expected<cv::Mat>(double)> grab;
    if (with_exposure) {
      grab = [&](double exposure) -> Expected<cv::Mat> {
        return RenderFrame(start, 1.0, exposure, 0.0, nullptr);
      };
    }
    Expected<vision::TeachPerception> p =
        vision::TeachPerception::Calibrate(RenderFrame(start, 1.0, 1.0, 0.0, nullptr), camera_,
                                           world_.route.start_curb_distance, options, grab);
    if (!p) throw std::runtime_error(p.error().message);
    return std::move(*p);
  }

  /// A pose `curb_distance` from the curb at arc length s, heading `heading` off the route.
  CurbPose PoseAt(double s, double curb_distance, double heading) const {
    const sim::Scene& scene = simulator_->scene();
    const double side = SideSign(world_.curb.side);
    const double lateral = scene.curb_inner_lateral() + side * curb_distance;
    CurbPose p;
    const Eigen::Vector2d xy = scene.route().PointAt(s, lateral);
    p.pose = Pose2{xy.x(), xy.y(), WrapAngle(scene.route().HeadingAt(s) + heading)};
    p.curb_distance = curb_distance;
    p.gamma = -heading;
    p.curb_visible = !scene.CurbDisguisedAt(s);
    return p;
  }

  /// Arc lengths on straight curb stretches: at least `margin` m from a corner or a route end.
  std::vector<double> StraightArcLengths(int per_segment, double margin = 3.5) const {
    std::vector<double> out;
    const std::vector<Eigen::Vector2d>& pts = simulator_->scene().route().points();
    double s0 = 0.0;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      const double length = (pts[i + 1] - pts[i]).norm();
      const double a = s0 + margin, b = s0 + length - margin;
      for (int k = 0; k < per_segment && b > a; ++k) {
        out.push_back(a + (b - a) * (k + 0.5) / per_segment);
      }
      s0 += length;
    }
    return out;
  }

 private:
  cv::Mat RenderFrame(const Pose2& pose, double gain, double exposure, double time,
                      const sim::Renderer::Selection* only) const {
    sim::RenderOptions options;
    options.gain = gain;
    options.exposure = exposure;
    return simulator_->RenderAt(pose, time, options, only);
  }

  static optics::TwoMirrorCamera LoadCamera(int scale_down, const optics::AsBuilt& as_built) {
    optics::TwoMirrorCameraConfig config =
        optics::LoadCameraYaml(SourcePath("config/thesis_camera.yaml"))->config();
    config.as_built = as_built;
    if (scale_down > 1) config = ScaledDown(config, scale_down);
    return *optics::TwoMirrorCamera::Create(config);
  }

  optics::TwoMirrorCamera render_camera_;
  optics::TwoMirrorCamera camera_;
  sim::World world_;
  std::unique_ptr<sim::Simulator> simulator_;
  mutable std::unique_ptr<sim::Renderer> renderer_;
  std::unique_ptr<sim::Renderer::Selection> selection_;  ///< null: whole frames
};

using omniguide::Percentile;  // NaN for no samples: a check on an empty run fails

/// Two measurements of a line are the same, every transition point bit for bit.
inline void ExpectSameLine(const vision::LineMeasurement& a, const vision::LineMeasurement& b) {
  EXPECT_EQ(a.found, b.found);
  EXPECT_EQ(a.gamma, b.gamma);
  EXPECT_EQ(a.distance, b.distance);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].pixel1, b.points[i].pixel1);
    EXPECT_EQ(a.points[i].pixel2, b.points[i].pixel2);
  }
}

}  // namespace omniguide::testing
