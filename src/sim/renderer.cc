#include "omniguide/sim/renderer.h"

#include "omniguide/core/floor.h"
#include "omniguide/core/hash.h"
#include "omniguide/core/hot_path.h"

#include <algorithm>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <thread>
#include <vector>

namespace omniguide::sim {
namespace {

// Colours (BGR reflectance / radiance) of things the world file does not set.
const Eigen::Vector3f kOutsideMirrors(0.05f, 0.05f, 0.05f);  // the enclosure seen past the rims
const Eigen::Vector3f kCameraBody(0.09f, 0.09f, 0.10f);      // lens and camera body
const Eigen::Vector3f kRobotBody(0.16f, 0.14f, 0.13f);       // the Pioneer's top plate
const Eigen::Vector3f kSkin(0.55f, 0.67f, 0.88f);            // a hand (RGB ≈ 224, 172, 140)
constexpr float kJointShade = 0.72f;                         // paving joints
constexpr float kJointHalfWidth = 0.006f;                    // m
constexpr float kRayStart = 1e-4f;  // m: hits count from here on (not the ray's own mirror)

// A 256 × 256 lattice of fixed pseudo-random values in [−1, 1] (tiles every 256 cells).
constexpr int kLatticeSide = 256;
const std::vector<float>& Lattice() {
  static const std::vector<float> lattice = [] {
    std::vector<float> values(kLatticeSide * kLatticeSide);
    for (std::size_t i = 0; i < values.size(); ++i) {
      values[i] = static_cast<float>(HashMix(i) & 0xFFFFFF) / 8388607.5f - 1.0f;
    }
    return values;
  }();
  return lattice;
}

// Value noise in [−1, 1] on a lattice of spacing `cell` (m), smooth-step bilinear.
inline float ValueNoise(float x, float y, float cell, std::uint64_t salt) {
  const float gx = x / cell + static_cast<float>(salt * 37),
              gy = y / cell + static_cast<float>(salt * 91);
  const float fx = std::floor(gx), fy = std::floor(gy);
  const int ix = static_cast<int>(fx) & (kLatticeSide - 1),
            iy = static_cast<int>(fy) & (kLatticeSide - 1);
  const int jx = (ix + 1) & (kLatticeSide - 1), jy = (iy + 1) & (kLatticeSide - 1);
  const float* lattice = Lattice().data();
  const float a = lattice[iy * kLatticeSide + ix], b = lattice[iy * kLatticeSide + jx];
  const float c = lattice[jy * kLatticeSide + ix], d = lattice[jy * kLatticeSide + jx];
  const float tx = gx - fx, ty = gy - fy;
  const float sx = tx * tx * (3.0f - 2.0f * tx), sy = ty * ty * (3.0f - 2.0f * ty);
  return (a + (b - a) * sx) * (1.0f - sy) + (c + (d - c) * sx) * sy;
}

// Standard normal quantiles at 4096 evenly spaced probabilities: a 12-bit hash chunk indexes
// one, so one 64-bit hash gives the noise of all three channels.
constexpr int kGaussianBits = 12;
const std::vector<float>& GaussianTable() {
  static const std::vector<float> table = [] {
    std::vector<float> values(1 << kGaussianBits);
    for (std::size_t i = 0; i < values.size(); ++i) {
      const double p = (i + 0.5) / values.size();
      double lo = -8.0, hi = 8.0;  // inverse normal CDF by bisection, built once
      for (int k = 0; k < 80; ++k) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      values[i] = static_cast<float>(0.5 * (lo + hi));
    }
    return values;
  }();
  return table;
}

// Two octaves of value noise (9 cm and 2.3 cm cells) baked once into a 512 × 512 tile at
// 1 cm per texel, so shading costs one bilinear lookup instead of two smooth-step ones. The
// tile repeats every 5.12 m, offset per surface kind. It is stored as each texel's 2 × 2
// neighbourhood (x, y), (x, y + 1), (x + 1, y), (x + 1, y + 1) in one run of four floats
// (pairs of rows interleaved, one column more for the wrap): a lookup reads one run, mostly
// one cache line, instead of two rows (2 MB in all).
constexpr int kTextureSide = 512;
constexpr int kTextureStride = kTextureSide + 1;  // columns per interleaved row pair
constexpr float kTexelsPerMetre = 100.0f;
const std::vector<float>& TextureTile() {
  static const std::vector<float> tile = [] {
    std::vector<float> values(kTextureSide * kTextureSide);
    for (int y = 0; y < kTextureSide; ++y) {
      for (int x = 0; x < kTextureSide; ++x) {
        const float mx = x / kTexelsPerMetre, my = y / kTexelsPerMetre;
        values[y * kTextureSide + x] =
            0.6f * ValueNoise(mx, my, 0.09f, 0) + 0.4f * ValueNoise(mx, my, 0.023f, 1);
      }
    }
    std::vector<float> pairs(static_cast<std::size_t>(2 * kTextureSide * kTextureStride));
    for (int y = 0; y < kTextureSide; ++y) {
      for (int x = 0; x < kTextureStride; ++x) {
        const int column = x % kTextureSide, below = (y + 1) % kTextureSide;
        const std::size_t at = 2 * static_cast<std::size_t>(y * kTextureStride + x);
        pairs[at] = values[y * kTextureSide + column];
        pairs[at + 1] = values[below * kTextureSide + column];
      }
    }
    return pairs;
  }();
  return tile;
}

// The texture factor of amplitude `amplitude` at (x, y) (m), read at (offset_x, offset_y)
// (texels) on the tile: bilinear between the four texels around it.
// `tile`: TextureTile's (held by the renderer: no initialisation guard in the loop).
inline float TextureAt(const float* tile, float amplitude, float offset_x, float offset_y, float x,
                       float y) {
  if (amplitude <= 0.0f) return 1.0f;
#if defined(__SSE2__)
  // x and y side by side, the same single-precision steps as below (the floor as FloorToInt:
  // a truncation, less one where that rounded up).
  const __m128 g =
      _mm_add_ps(_mm_mul_ps(_mm_setr_ps(x, y, 0.0f, 0.0f), _mm_set1_ps(kTexelsPerMetre)),
                 _mm_setr_ps(offset_x, offset_y, 0.0f, 0.0f));
  const __m128i truncated = _mm_cvttps_epi32(g);
  const __m128i floored =
      _mm_add_epi32(truncated, _mm_castps_si128(_mm_cmplt_ps(g, _mm_cvtepi32_ps(truncated))));
  const __m128 fraction = _mm_sub_ps(g, _mm_cvtepi32_ps(floored));
  const __m128i wrapped = _mm_and_si128(floored, _mm_set1_epi32(kTextureSide - 1));
  const int ix = _mm_cvtsi128_si32(wrapped), iy = _mm_cvtsi128_si32(_mm_srli_si128(wrapped, 4));
  // [top-left, bottom-left, top-right, bottom-right] → left and right, then top and bottom.
  const __m128 run = _mm_loadu_ps(tile + 2 * static_cast<std::size_t>(iy * kTextureStride + ix));
  const __m128 left = run, right = _mm_movehl_ps(run, run);
  const __m128 tx = _mm_shuffle_ps(fraction, fraction, _MM_SHUFFLE(0, 0, 0, 0));
  const __m128 rows = _mm_add_ps(left, _mm_mul_ps(tx, _mm_sub_ps(right, left)));
  const float top = _mm_cvtss_f32(rows),
              bottom = _mm_cvtss_f32(_mm_shuffle_ps(rows, rows, _MM_SHUFFLE(1, 1, 1, 1)));
  const float ty = _mm_cvtss_f32(_mm_shuffle_ps(fraction, fraction, _MM_SHUFFLE(1, 1, 1, 1)));
#else
  const float gx = x * kTexelsPerMetre + offset_x, gy = y * kTexelsPerMetre + offset_y;
  const int floor_x = FloorToInt(gx), floor_y = FloorToInt(gy);
  const float tx = gx - static_cast<float>(floor_x), ty = gy - static_cast<float>(floor_y);
  const int ix = floor_x & (kTextureSide - 1), iy = floor_y & (kTextureSide - 1);
  const float* run = tile + 2 * static_cast<std::size_t>(iy * kTextureStride + ix);
  const float top = run[0] + tx * (run[2] - run[0]);
  const float bottom = run[1] + tx * (run[3] - run[1]);
#endif
  return 1.0f + amplitude * (top + ty * (bottom - top));
}

// Each surface kind reads the tile at its own offset (from its salt) so they do not line up.
inline float TextureOffsetX(std::uint64_t salt) { return static_cast<float>(salt * 131); }
inline float TextureOffsetY(std::uint64_t salt) { return static_cast<float>(salt * 257); }

// The texture salts of the surfaces.
constexpr std::uint64_t kCurbSalt = 11, kRoadSalt = 21, kSidewalkSalt = 31, kPlantingSalt = 41;

// Whether two boxes are the same, to the bit.
bool SameBox(const OrientedBox& a, const OrientedBox& b) {
  return a.centre == b.centre && a.half == b.half && a.cos_yaw == b.cos_yaw &&
         a.sin_yaw == b.sin_yaw && a.bound_radius == b.bound_radius;
}

// Whether `coordinate` (m) lies within a joint's half width of a multiple of `spacing` (m),
// given `inverse_spacing` = 1 / spacing (a product per ray, not a division; 0: no joints).
inline bool NearJoint(double coordinate, double spacing, double inverse_spacing) {
  if (!(inverse_spacing > 0.0)) return false;
  const double cells = coordinate * inverse_spacing;
  const double f = cells - FloorToInt(cells);
  return std::min(f, 1.0 - f) * spacing < kJointHalfWidth;
}

// The last step of a pixel: the glare spot, exposure and gain, the sensor's noise (a hash of
// the frame's noise key and the pixel, so the image does not depend on the thread count), and
// rounding to 8 bits.
class PixelWriter {
 public:
  PixelWriter(const FrameState& frame, const RenderOptions& options, const World& world,
              cv::Mat& image)
      : data_(image.data),
        noise_key_(frame.noise_key),
        scale_(static_cast<float>(255.0 * options.exposure * options.gain)),
        sigma_(options.noise ? static_cast<float>(world.noise.image_sigma) : 0.0f),
        glare_(world.lighting.glare),
        glare_on_(glare_.enabled && frame.time >= glare_.start && frame.time <= glare_.end),
        glare_limit_(static_cast<float>(std::cos(3.0 * glare_.radius))),
        gaussian_(GaussianTable().data()) {}

  void Write(const Renderer::PixelRay& ray, Eigen::Vector3f radiance) const {
    if (glare_on_ && ray.glare_cosine > glare_limit_) {
      const float angle =
          std::acos(std::min(1.0f, ray.glare_cosine)) / static_cast<float>(glare_.radius);
      radiance.array() += static_cast<float>(glare_.intensity) * std::exp(-angle * angle);
    }
    uchar* pixel = data_ + 3 * static_cast<std::size_t>(ray.pixel);
    const std::uint64_t hash =
        sigma_ > 0.0f
            ? HashMix(noise_key_ ^ (static_cast<std::uint64_t>(ray.pixel) * 0x9E3779B97F4A7C15ull))
            : 0;
    const auto noise = [&](int c) {
      return gaussian_[(hash >> (kGaussianBits * c)) & ((1u << kGaussianBits) - 1)];
    };
#if defined(__SSE2__)
    // The three channels at once, the same single-precision steps as below: max(x, 0) gives 0
    // for a NaN as the comparison does, and the conversion truncates as the cast does.
    __m128 value = _mm_mul_ps(_mm_setr_ps(radiance.x(), radiance.y(), radiance.z(), 0.0f),
                              _mm_set1_ps(scale_));
    if (sigma_ > 0.0f) {
      value = _mm_add_ps(
          value, _mm_mul_ps(_mm_set1_ps(sigma_), _mm_setr_ps(noise(0), noise(1), noise(2), 0.0f)));
    }
    const __m128 rounded = _mm_add_ps(value, _mm_set1_ps(0.5f));
    const __m128 clamped = _mm_min_ps(_mm_max_ps(rounded, _mm_setzero_ps()), _mm_set1_ps(255.0f));
    __m128i bytes = _mm_cvttps_epi32(clamped);
    bytes = _mm_packus_epi16(_mm_packs_epi32(bytes, bytes), bytes);
    const auto packed = static_cast<std::uint32_t>(_mm_cvtsi128_si32(bytes));
    pixel[0] = static_cast<uchar>(packed);
    pixel[1] = static_cast<uchar>(packed >> 8);
    pixel[2] = static_cast<uchar>(packed >> 16);
#else
    for (int c = 0; c < 3; ++c) {
      float value = radiance(c) * scale_;
      if (sigma_ > 0.0f) value += sigma_ * noise(c);
      // Compared so that a NaN radiance (a world beyond what its reader checks) becomes black
      // instead of an undefined float-to-byte conversion (fmax/fmin do the same as calls).
      const float rounded = value + 0.5f;
      pixel[c] = static_cast<uchar>(rounded > 0.0f ? (rounded < 255.0f ? rounded : 255.0f) : 0.0f);
    }
#endif
  }

 private:
  uchar* data_;
  std::uint64_t noise_key_;
  float scale_, sigma_;
  const Glare& glare_;
  bool glare_on_;
  float glare_limit_;
  const float* gaussian_;
};

}  // namespace

bool RenderOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (threads < 1 || threads > 64) return fail("threads must be in [1, 64]");
  if (!(exposure > 0.0) || !std::isfinite(exposure)) return fail("exposure must be > 0");
  if (!(gain > 0.0) || !std::isfinite(gain)) return fail("gain must be > 0");
  if (!(max_distance > 0.0f)) return fail("max_distance must be > 0");
  return true;
}

double SunGainAt(const Lighting& lighting, double time) {
  double gain = 1.0;
  for (const CloudEvent& cloud : lighting.clouds) {
    double weight = 0.0;  // 0 clear … 1 fully shaded, with linear ramps at both ends
    if (time >= cloud.start && time <= cloud.end) {
      weight = 1.0;
      if (cloud.ramp > 0.0) {
        weight =
            std::min({1.0, (time - cloud.start) / cloud.ramp, (cloud.end - time) / cloud.ramp});
      }
    }
    gain *= 1.0 - weight * (1.0 - cloud.gain);
  }
  return gain;
}

Renderer::Renderer(const optics::TwoMirrorCamera& camera, const Scene& scene, RenderView view)
    : camera_(camera), scene_(scene), texture_tile_(TextureTile().data()) {
  const int width = camera.config().width, height = camera.config().height;
  background_ = cv::Mat(height, width, CV_8UC3);
  const auto to_bgr = [](const Eigen::Vector3f& c) {
    return cv::Vec3b(static_cast<uchar>(c.x() * 255.0f), static_cast<uchar>(c.y() * 255.0f),
                     static_cast<uchar>(c.z() * 255.0f));
  };
  const Lighting& light = scene.world().lighting;
  const Eigen::Vector3f glare_direction(
      static_cast<float>(std::cos(light.glare.elevation) * std::sin(light.glare.azimuth)),
      static_cast<float>(std::cos(light.glare.elevation) * std::cos(light.glare.azimuth)),
      static_cast<float>(std::sin(light.glare.elevation)));
  const Pose3 T_base_cam = camera.T_base_cam();
  rays_.reserve(static_cast<std::size_t>(width) * height * 2 / 3);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector2d pixel(u, v);
      std::optional<optics::MirrorId> mirror;
      std::optional<optics::MirrorRay> ray;
      switch (view) {
        case RenderView::kComposite:
          mirror = camera.MirrorAtPixel(pixel);
          if (mirror) ray = camera.BackProject(pixel, *mirror);
          break;
        case RenderView::kMirror2Alone:
          mirror = optics::MirrorId::kMirror2;
          ray = camera.BackProject(pixel, *mirror);
          break;
        case RenderView::kMirror1Alone: {
          mirror = optics::MirrorId::kMirror1;
          const Eigen::Vector2d offset =
              (pixel - camera.principal_point()) / camera.focal_length_px();
          const optics::HyperbolicMirror& m1 = camera.mirror(*mirror);
          if (offset.norm() <= m1.rim_image_tangent()) {
            const std::optional<Eigen::Vector3d> hit =
                m1.PointOnLensRay(Eigen::Vector3d(offset.x(), offset.y(), 1.0).normalized());
            if (hit)
              ray = optics::MirrorRay{*mirror, Eigen::Vector3d::Zero(), hit->normalized(), *hit};
          }
          break;
        }
        case RenderView::kPerspective: {
          // Forward (+x), image right = base right (−y), image down = base down (−z).
          const double f = 0.5 * width;
          const Eigen::Vector3d d_base =
              Eigen::Vector3d(f, -(u - 0.5 * (width - 1)), -(v - 0.5 * (height - 1))).normalized();
          const Eigen::Vector3d d_ccs = camera.T_base_cam().linear().transpose() * d_base;
          ray = optics::MirrorRay{optics::MirrorId::kMirror1, Eigen::Vector3d::Zero(), d_ccs,
                                  Eigen::Vector3d::Zero()};
          break;
        }
      }
      if (!ray) {
        background_.at<cv::Vec3b>(v, u) = to_bgr(kOutsideMirrors);
        continue;
      }
      // Pixels whose scene ray runs into the camera's own body see the body.
      const Eigen::Vector3d far = ray->reflection_point + 50.0 * ray->direction;
      const bool sees_body =
          view != RenderView::kPerspective && mirror == optics::MirrorId::kMirror2 &&
          (camera.is_nominal()
               ? camera.CheckVisibility(far, *mirror) == optics::Visibility::kBlockedByCameraBody
               : camera.SegmentHitsCameraBody(ray->reflection_point, far));
      if (sees_body) {
        background_.at<cv::Vec3b>(v, u) = to_bgr(kCameraBody);
        continue;
      }
      background_.at<cv::Vec3b>(v, u) = cv::Vec3b(0, 0, 0);
      PixelRay entry;
      entry.pixel = static_cast<std::uint32_t>(v * width + u);
      entry.origin = (T_base_cam * ray->reflection_point).cast<float>();
      entry.direction = (T_base_cam.linear() * ray->direction).normalized().cast<float>();
      entry.glare_cosine = (light.glare.enabled && view != RenderView::kPerspective &&
                            mirror == optics::MirrorId::kMirror1)
                               ? ray->direction.cast<float>().dot(glare_direction)
                               : -2.0f;
      entry.sector = static_cast<std::uint16_t>(AzimuthCull::SectorOf(entry.direction));
      entry.constants = scene.ConstantsOf(entry.origin, entry.direction, kRayStart);
      ray_spread_ = std::max(ray_spread_, ray->reflection_point.norm());
      rays_.push_back(entry);
    }
  }
  // Joints are drawn on the sidewalk only (Shade).
  const World& world = scene.world();
  joint_spacing_ = world.sidewalk.tile;
  inverse_joint_spacing_ = joint_spacing_ > 0.0 ? 1.0 / joint_spacing_ : 0.0;
  const auto paint = [](const Surface& surface, std::uint64_t salt) {
    return GroundPaint{surface.colour, surface.texture, TextureOffsetX(salt), TextureOffsetY(salt)};
  };
  road_paint_ = paint(world.road, kRoadSalt);
  sidewalk_paint_ = paint(world.sidewalk, kSidewalkSalt);
  planting_paint_ = paint(world.planting, kPlantingSalt);
  curb_paint_ = paint(world.curb.surface, kCurbSalt);
  disguised_curb_paint_ = paint(world.sidewalk, kCurbSalt);
  sun_direction_ = Eigen::Vector3f(
      static_cast<float>(std::cos(light.sun_elevation) * std::cos(light.sun_azimuth)),
      static_cast<float>(std::cos(light.sun_elevation) * std::sin(light.sun_azimuth)),
      static_cast<float>(std::sin(light.sun_elevation)));
}

inline Eigen::Vector3f Renderer::GroundAlbedo(const Eigen::Vector3f& point, const RouteLocation& at,
                                              float& texture) const {
  const SurfaceKind kind = scene_.GroundKindOf(at);
  const GroundPaint* paint = &road_paint_;
  if (kind == SurfaceKind::kSidewalk) {
    paint = &sidewalk_paint_;
  } else if (kind == SurfaceKind::kPlanting) {
    paint = &planting_paint_;
  } else if (kind == SurfaceKind::kCurbTop) {
    paint = scene_.CurbDisguisedAt(at.s) ? &disguised_curb_paint_ : &curb_paint_;
  }
  texture = TextureAt(texture_tile_, paint->texture, paint->offset_x, paint->offset_y, point.x(),
                      point.y());
  if (kind == SurfaceKind::kSidewalk && (NearJoint(at.s, joint_spacing_, inverse_joint_spacing_) ||
                                         NearJoint(at.lateral - scene_.curb_inner_lateral(),
                                                   joint_spacing_, inverse_joint_spacing_))) {
    texture *= kJointShade;
  }
  return paint->colour;
}

Eigen::Vector3f Renderer::SkyRadiance(float rise, float sun_gain) const {
  // A little darker toward the zenith, dimmer under clouds.
  const float brightness = (1.0f - 0.35f * std::max(0.0f, rise)) * (0.55f + 0.45f * sun_gain);
  return scene_.world().lighting.sky * brightness;
}

Renderer::FrameLight Renderer::LightOf(const FrameState& frame) const {
  FrameLight light;
  light.sun_gain = static_cast<float>(SunGainAt(scene_.world().lighting, frame.time));
  light.ground_irradiance = Irradiance(Eigen::Vector3f::UnitZ(), light.sun_gain);
  Hit body;
  body.kind = SurfaceKind::kRobotBody;
  for (int face = 0; face < 6; ++face) {
    body.normal = Scene::BodyFaceNormal(frame.dynamic.robot_body, face);
    light.body_radiance[face] =
        Shade(body, Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero(), light.sun_gain);
  }
  return light;
}

float Renderer::Irradiance(const Eigen::Vector3f& normal, float sun_gain) const {
  const Lighting& light = scene_.world().lighting;
  const float lambert = std::max(0.0f, normal.dot(sun_direction_));
  return static_cast<float>(light.ambient) +
         static_cast<float>(light.sun_intensity) * sun_gain * lambert;
}

Eigen::Vector3f Renderer::Shade(const std::optional<Hit>& hit, const Eigen::Vector3f& origin,
                                const Eigen::Vector3f& direction, float sun_gain) const {
  const World& world = scene_.world();
  if (!hit) return SkyRadiance(direction.z(), sun_gain);
  const Eigen::Vector3f point = origin + hit->t * direction;
  Eigen::Vector3f albedo;
  float texture = 1.0f;
  switch (hit->kind) {
    case SurfaceKind::kMarker:
      return world.markers[hit->index].colour;  // self-luminous, so they stand out
    case SurfaceKind::kBoard: {  // self-luminous black and white squares in a white margin
      const Checkerboard& board = world.boards[hit->index];
      const Eigen::Vector3d local = board.T_world_board.inverse() * point.cast<double>();
      const int col = static_cast<int>(std::floor(local.x() / board.square));
      const int row = static_cast<int>(std::floor(local.y() / board.square));
      const bool inside = col >= 0 && row >= 0 && col < board.cols && row < board.rows;
      const bool black = inside && (col + row) % 2 == 0;
      return black ? Eigen::Vector3f(0.06f, 0.06f, 0.06f) : Eigen::Vector3f(0.94f, 0.94f, 0.94f);
    }
    case SurfaceKind::kObstacle:
      albedo = world.obstacles[hit->index].colour;
      break;
    case SurfaceKind::kLeg:
      albedo = world.follower.colour;
      break;
    case SurfaceKind::kPedestrian:
      albedo = world.pedestrians[hit->index].colour;
      break;
    case SurfaceKind::kRobotBody:
      albedo = kRobotBody;
      break;
    case SurfaceKind::kHand:
      albedo = kSkin;
      break;
    case SurfaceKind::kCurbTop:
    case SurfaceKind::kCurbSide: {
      // Where along the route only matters for a disguised stretch (a route lookup each).
      const bool disguised =
          !world.curb.disguised.empty() &&
          scene_.CurbDisguisedAt(scene_.route().Locate(point.head<2>().cast<double>()).s);
      const GroundPaint& paint = disguised ? disguised_curb_paint_ : curb_paint_;
      albedo = paint.colour;
      texture = TextureAt(texture_tile_, paint.texture, paint.offset_x, paint.offset_y,
                          point.x() + point.z(), point.y() + point.z());
      break;
    }
    default: {  // the ground plane
      RouteLocation at = hit->route;
      if (!hit->has_route) at = scene_.route().Locate(point.head<2>().cast<double>());
      albedo = GroundAlbedo(point, at, texture);
      break;
    }
  }
  return albedo * (Irradiance(hit->normal, sun_gain) * texture);
}

OMNIGUIDE_HOT_PATH void Renderer::RenderRange(const FrameState& frame, const RenderOptions& options,
                                              const AzimuthCull& cull, bool body_on_robot,
                                              const PixelRay* begin, const PixelRay* end,
                                              cv::Mat& image) const {
  // The base moves in the plane: a ray goes into the world by a turn about z and a shift in
  // x, y (6 products instead of a 3 × 3 matrix's 18); its heights stay as traced.
  const Pose2& T_world_base = frame.dynamic.T_world_base;
  const float cos_yaw = static_cast<float>(std::cos(T_world_base.yaw)),
              sin_yaw = static_cast<float>(std::sin(T_world_base.yaw));
  const float base_x = static_cast<float>(T_world_base.x),
              base_y = static_cast<float>(T_world_base.y);
  const World& world = scene_.world();
  const FrameLight light = LightOf(frame);
  const float curb_height = static_cast<float>(world.curb.height);
  // The street-only query (Scene::IntersectStreet) serves a ray when the frame has no
  // checkerboard, the cull is on (every curb piece is tested otherwise) and the body's and the
  // hand's bits are below 64 (else nothing is culled).
  const std::size_t body_bit = scene_.BodyBit(frame.dynamic);
  const bool street_frame = options.cull && !scene_.has_boards() && body_bit + 1 < 64;
  const std::uint64_t body_mask = street_frame ? std::uint64_t{1} << body_bit : 0;
  // The bits a street-only ray may have set: the body's (checked apart), and the hand's when
  // there is no hand.
  const std::uint64_t street_solids =
      street_frame ? body_mask | (frame.dynamic.hand.empty() ? body_mask << 1 : 0) : 0;
  const PixelWriter writer(frame, options, world, image);
  for (const PixelRay* it = begin; it != end; ++it) {
    const PixelRay& ray = *it;
    const Eigen::Vector3f& o = ray.origin;
    const Eigen::Vector3f& d = ray.direction;
    const RayConstants& fixed = ray.constants;
    const bool ground_in_range =
        fixed.t_ground > kRayStart && fixed.t_ground < options.max_distance;
    std::uint64_t solids = cull.masks[ray.sector];
    if (options.cull && (solids & ~street_solids) != 0) {
      // Of the solids in its sector, only those its path comes near: it ends at the ground.
      solids &= cull.ReachableWithin((ground_in_range ? fixed.t_ground : options.max_distance) *
                                     d.head<2>().norm());
    }
    // Most rays can meet only the street (or the robot's body): the cull leaves them no solid
    // but the body (and the hand when there is none).
    const bool street_solids_only = street_frame && (solids & ~street_solids) == 0;
    const bool body_in_range = body_on_robot && (solids & body_mask) != 0 &&
                               fixed.t_body > kRayStart && fixed.t_body < options.max_distance;
    const bool street_only =
        street_solids_only &&
        (body_on_robot ? !body_in_range || (ground_in_range && fixed.t_body >= fixed.t_ground)
                       : (solids & body_mask) == 0);
    // The sky and the robot's body need no world-frame ray.
    if (street_only && d.z() >= 0.0f && o.z() > curb_height) {
      writer.Write(ray, SkyRadiance(d.z(), light.sun_gain));  // nothing above the curb rises
      continue;
    }
    if (street_solids_only && body_in_range && fixed.t_body <= fixed.t_curb_top) {
      // The body, met before the ray is down to the curb's height (Scene::Intersect).
      writer.Write(ray, light.body_radiance[static_cast<std::size_t>(fixed.body_face)]);
      continue;
    }
    const Eigen::Vector3f origin(cos_yaw * o.x() - sin_yaw * o.y() + base_x,
                                 sin_yaw * o.x() + cos_yaw * o.y() + base_y, o.z());
    const Eigen::Vector3f direction(cos_yaw * d.x() - sin_yaw * d.y(),
                                    sin_yaw * d.x() + cos_yaw * d.y(), d.z());
    RouteLocation at;
    bool located = false;
    if (street_only && ground_in_range) {
      // On the ground, unless the ray may meet the curb on its way down (a few rays in ten).
      const Eigen::Vector3f ground = origin + fixed.t_ground * direction;
      const Eigen::Vector2d ground_xy(ground.x(), ground.y());
      at = scene_.route().Locate(ground_xy);
      located = true;
      if (scene_.GroundHitMissesCurb(at, fixed.curb_reach) ||
          scene_.RayMissesCurb(origin, direction, fixed, ground_xy)) {
        float texture = 1.0f;
        const Eigen::Vector3f albedo = GroundAlbedo(ground, at, texture);
        writer.Write(ray, albedo * (light.ground_irradiance * texture));
        continue;
      }
    }
    RayConstants constants = fixed;
    constants.body_known = body_on_robot;
    const std::optional<Hit> hit =
        street_only ? scene_.IntersectStreet(origin, direction, constants, kRayStart,
                                             options.max_distance, located ? &at : nullptr)
                    : scene_.Intersect(origin, direction, frame.dynamic, kRayStart,
                                       options.max_distance, solids, !options.cull, &constants);
    writer.Write(ray, Shade(hit, origin, direction, light.sun_gain));
  }
}

cv::Mat Renderer::Render(const FrameState& frame, const RenderOptions& options,
                         const Selection* only) const {
  cv::Mat image = background_.clone();
  const Pose3 T_world_cam = ToPose3(frame.dynamic.T_world_base) * camera_.T_base_cam();
  const std::vector<PixelRay>& rays = only ? only->rays : rays_;
  AzimuthCull cull;
  if (options.cull) {
    cull = scene_.CullByAzimuth(frame.dynamic, T_world_cam.translation().head<2>(),
                                frame.dynamic.T_world_base.yaw, ray_spread_);
  } else {
    cull.masks.fill(~std::uint64_t{0});
  }
  // The rays know where they meet the robot's own body; a frame may put it elsewhere.
  const bool body_on_robot =
      SameBox(frame.dynamic.robot_body, Scene::RobotBody(frame.dynamic.T_world_base));
  const int threads = std::max(1, options.threads);
  if (threads == 1) {
    RenderRange(frame, options, cull, body_on_robot, rays.data(), rays.data() + rays.size(), image);
    return image;
  }
  // Blocks dealt round-robin, not one half each: a ray's cost depends on what it meets (sky,
  // ground, an obstacle), which varies across the image, so halves would leave one thread
  // idle. Each pixel is its own, so the image does not depend on the split.
  constexpr std::size_t kBlock = 2048;
  std::vector<std::thread> workers;
  for (int k = 0; k < threads; ++k) {
    if (k * kBlock >= rays.size()) break;
    workers.emplace_back([&, k] {
      for (std::size_t begin = k * kBlock; begin < rays.size(); begin += threads * kBlock) {
        const std::size_t end = std::min(rays.size(), begin + kBlock);
        RenderRange(frame, options, cull, body_on_robot, rays.data() + begin, rays.data() + end,
                    image);
      }
    });
  }
  for (std::thread& worker : workers) worker.join();
  return image;
}

Renderer::Selection Renderer::Select(const cv::Mat& mask) const {
  Selection selection;
  if (mask.size() != background_.size() || mask.type() != CV_8UC1) return selection;
  const int width = background_.cols;
  for (const PixelRay& ray : rays_) {
    if (mask.at<uchar>(static_cast<int>(ray.pixel / width), static_cast<int>(ray.pixel % width))) {
      selection.rays.push_back(ray);
    }
  }
  return selection;
}

}  // namespace omniguide::sim
