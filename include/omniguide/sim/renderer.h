// Ray-traced images of the two-mirror camera in a simulated world.
//
// A per-pixel ray table is built once from the camera model: for each pixel inside a mirror's
// image, the reflection point on the mirror and the scene direction (exact back-projection,
// moved into the base frame by T_base_cam: the camera is rigid on the robot). Each frame moves
// the table into the world by the planar T_world_base and intersects it with the scene. Shading:
// Lambertian sun + ambient, procedural texture, an exposure × gain model clipped to 8 bits,
// per-pixel sensor noise from a counter-based hash (so the image does not depend on the thread
// count), and the glare spot. Pixels that see the camera body, or lie outside both mirrors, are
// dark.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "omniguide/optics/two_mirror_camera.h"
#include "omniguide/sim/scene.h"

namespace omniguide::sim {

struct RenderOptions {
  int threads = 2;              ///< rows are split across this many threads (≥ 1)
  double exposure = 1.0;        ///< relative exposure
  double gain = 1.0;            ///< sensor gain
  bool noise = true;            ///< add the world's image noise
  float max_distance = 200.0f;  ///< m; beyond is sky
  /// Skip what a ray cannot reach: per azimuth sector the solids no ray of the sector meets,
  /// and the curb pieces far from a ray's ground hit (exact: the image is the same byte for
  /// byte; off only to show that).
  bool cull = true;
  bool IsValid(std::string* error) const;
};

/// Everything the renderer needs that changes per frame.
struct FrameState {
  double time = 0.0;            ///< s, for lighting events
  std::uint64_t noise_key = 0;  ///< distinct per frame (and seed): the noise pattern
  DynamicState dynamic;
};

/// What a renderer's image shows.
enum class RenderView {
  kComposite,     ///< the real camera: Mirror 2 in the centre, Mirror 1's ring around it
  kMirror1Alone,  ///< Mirror 1's whole disc, as if Mirror 2 were not there (Fig. 3.8)
  kMirror2Alone,  ///< Mirror 2's disc only
  kPerspective,   ///< a 90° pinhole view from O₁, looking forward along the base x axis
};

class Renderer {
 public:
  /// One pixel's fixed ray: the camera is rigid on the robot, so it is traced once.
  struct PixelRay {
    std::uint32_t pixel;        ///< row-major index
    Eigen::Vector3f origin;     ///< reflection point, base frame (m)
    Eigen::Vector3f direction;  ///< unit scene direction, base frame
    float glare_cosine;         ///< cos of the angle to the glare spot (−2: no glare)
    std::uint16_t sector;       ///< AzimuthCull sector of the direction in the base frame
    RayConstants constants;     ///< the same in every frame: the base moves in the plane
  };
  /// The rays of some pixels (Select), for rendering only those.
  struct Selection {
    std::vector<PixelRay> rays;
  };

  Renderer(const optics::TwoMirrorCamera& camera, const Scene& scene,
           RenderView view = RenderView::kComposite);

  /// Renders one 8-bit BGR frame. Deterministic for the same inputs. With `only`, traces only
  /// the selected pixels: they are then equal, byte for byte, to the whole frame's; the
  /// others keep the constant background (outside the mirrors, the camera body) or are black.
  cv::Mat Render(const FrameState& frame, const RenderOptions& options,
                 const Selection* only = nullptr) const;

  /// The rays of the pixels `mask` marks (CV_8UC1 of the image size, non-zero: selected); an
  /// empty or mis-sized mask selects none.
  Selection Select(const cv::Mat& mask) const;

  /// Number of pixels that trace a ray (the rest are constant).
  std::size_t ray_count() const { return rays_.size(); }

 private:
  // `body_on_robot`: the frame's body is the robot's own at its pose, where the rays'
  // constants put it (RayConstants::body_known).
  void RenderRange(const FrameState& frame, const RenderOptions& options, const AzimuthCull& cull,
                   bool body_on_robot, const PixelRay* begin, const PixelRay* end,
                   cv::Mat& image) const;
  // What a frame's shading needs that is the same for every ray, worked out once per frame
  // by the same functions Shade uses.
  struct FrameLight {
    float sun_gain = 1.0f;                         // the clouds' factor on the sun
    float ground_irradiance = 0.0f;                // Irradiance of a ground hit (its normal is +z)
    std::array<Eigen::Vector3f, 6> body_radiance;  // Shade of the robot's body, per face
  };
  FrameLight LightOf(const FrameState& frame) const;
  // How one kind of ground looks: its colour, and its texture's amplitude and where on the
  // texture tile it reads (texels; each kind its own place, so they do not line up).
  struct GroundPaint {
    Eigen::Vector3f colour = Eigen::Vector3f::Zero();
    float texture = 0.0f;
    float offset_x = 0.0f, offset_y = 0.0f;
  };
  // The ground's colour at `point` (world, z = 0), which lies at `at` along the route, and its
  // texture factor (paving joints included).
  Eigen::Vector3f GroundAlbedo(const Eigen::Vector3f& point, const RouteLocation& at,
                               float& texture) const;
  // The sky's radiance along a direction of height `rise` (its z component).
  Eigen::Vector3f SkyRadiance(float rise, float sun_gain) const;
  // Ambient plus the sun (scaled by the clouds' `sun_gain`) on a surface of unit `normal`.
  float Irradiance(const Eigen::Vector3f& normal, float sun_gain) const;
  // The radiance of `hit` (nullopt: the sky) on the ray origin + t·direction (world frame).
  Eigen::Vector3f Shade(const std::optional<Hit>& hit, const Eigen::Vector3f& origin,
                        const Eigen::Vector3f& direction, float sun_gain) const;

  const optics::TwoMirrorCamera& camera_;
  const Scene& scene_;
  const float* texture_tile_;  // the ground's texture, one tile for the renderer's life
  std::vector<PixelRay> rays_;
  cv::Mat background_;  // the constant pixels: outside the mirrors, the camera body
  Eigen::Vector3f sun_direction_;
  double ray_spread_ = 0.0;             // m: the farthest reflection point from the CCS origin
  double joint_spacing_ = 0.0;          // m: the sidewalk's paving joints
  double inverse_joint_spacing_ = 0.0;  // 1 / the sidewalk's joint spacing (0: no joints)
  // Road, sidewalk, planting, the curb's top, and the curb's top where it is disguised.
  GroundPaint road_paint_, sidewalk_paint_, planting_paint_, curb_paint_, disguised_curb_paint_;
};

/// Sunlight multiplier at time t from the world's cloud events (1 when clear).
double SunGainAt(const Lighting& lighting, double time);

}  // namespace omniguide::sim
