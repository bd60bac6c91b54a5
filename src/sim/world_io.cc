#include <fmt/format.h>

#include <cmath>
#include <tuple>

#include "core/strict_yaml.h"
#include "omniguide/core/text_io.h"
#include "omniguide/core/units.h"
#include "omniguide/robot/interfaces.h"
#include "omniguide/sim/world.h"

namespace omniguide::sim {

const char* ToString(ObstacleType type) {
  switch (type) {
    case ObstacleType::kBox:
      return "box";
    case ObstacleType::kCylinder:
      return "cylinder";
    case ObstacleType::kMat:
      return "mat";
    case ObstacleType::kOverhang:
      return "overhang";
  }
  return "?";
}
namespace {

constexpr int kWorldFileVersion = 1;

using yaml::Object;

Expected<Colour> ReadColour(const Object& object, std::string_view key) {
  std::vector<double> rgb;
  OMNIGUIDE_ASSIGN_OR_RETURN(rgb, object.Numbers(key, 3));
  for (double channel : rgb) {
    if (channel < 0.0 || channel > 255.0) {
      return object.Fail(key, "colour channels must be in [0, 255] (RGB)");
    }
  }
  return Colour(static_cast<float>(rgb[2] / 255.0), static_cast<float>(rgb[1] / 255.0),
                static_cast<float>(rgb[0] / 255.0));
}

Expected<double> ReadPositive(const Object& object, std::string_view key) {
  double value = 0.0;
  OMNIGUIDE_ASSIGN_OR_RETURN(value, object.Number(key));
  if (value <= 0.0) return object.Fail(key, "must be > 0");
  return value;
}

Expected<double> ReadNonNegativeOr(const Object& object, std::string_view key, double fallback) {
  std::optional<double> value;
  OMNIGUIDE_ASSIGN_OR_RETURN(value, object.OptionalNumber(key));
  if (!value) return fallback;
  if (*value < 0.0) return object.Fail(key, "must be >= 0");
  return *value;
}

// Like ReadNonNegativeOr, with an upper bound too (a value beyond it has no meaning, and a
// huge one overflows the renderer's radiance into NaN).
Expected<double> ReadRangeOr(const Object& object, std::string_view key, double fallback,
                             double high, const std::string& why) {
  double value = 0.0;
  OMNIGUIDE_ASSIGN_OR_RETURN(value, ReadNonNegativeOr(object, key, fallback));
  if (value > high) {
    return object.Fail(key, fmt::format("must be in [0, {:g}] ({})", high, why));
  }
  return value;
}

/// Relative radiances (sun, ambient light, cloud gain, glare): the shipped worlds use 0.3-0.8;
/// ten times a full pixel is already white at any exposure the controller sets.
constexpr double kMaxRelativeRadiance = 10.0;
const char* const kRadianceWhy = "relative radiance; the shipped worlds use 0.3-0.8";

// A list of [a, b] pairs, e.g. time intervals or (t, v) samples.
Expected<std::vector<std::pair<double, double>>> ReadPairs(const Object& object,
                                                           std::string_view key) {
  std::vector<std::pair<double, double>> pairs;
  if (!object.Has(key)) return pairs;
  std::vector<std::vector<double>> rows;
  OMNIGUIDE_ASSIGN_OR_RETURN(rows, object.NumberRows(key, 2));
  for (const std::vector<double>& row : rows) pairs.emplace_back(row[0], row[1]);
  return pairs;
}

Expected<Surface> ReadSurface(const Object& parent, std::string_view key, Surface surface) {
  if (!parent.Has(key)) return surface;
  Expected<Object> child = parent.Child(key);
  if (!child) return child.error();
  const Object& object = *child;
  if (Status s = object.CheckKeys({"colour", "texture", "tile"}); !s) return s.error();
  if (object.Has("colour")) {
    OMNIGUIDE_ASSIGN_OR_RETURN(surface.colour, ReadColour(object, "colour"));
  }
  double texture = 0.0;
  OMNIGUIDE_ASSIGN_OR_RETURN(texture, ReadNonNegativeOr(object, "texture", surface.texture));
  if (texture > 1.0) return object.Fail("texture", "must be in [0, 1]");
  surface.texture = static_cast<float>(texture);
  double tile = 0.0;
  OMNIGUIDE_ASSIGN_OR_RETURN(tile, ReadNonNegativeOr(object, "tile", surface.tile));
  surface.tile = static_cast<float>(tile);
  return surface;
}

Status ReadRoute(const Object& root, World& world) {
  Expected<Object> route = root.Child("route");
  if (!route) return route.error();
  if (Status s = route->CheckKeys({"centerline", "width", "start_curb_distance"}); !s) return s;
  std::vector<std::vector<double>> points;
  OMNIGUIDE_ASSIGN_OR_RETURN(points, route->NumberRows("centerline", 2));
  if (points.size() < 2) return route->Fail("centerline", "needs at least two points");
  for (std::size_t i = 0; i < points.size(); ++i) {
    world.route.centerline.emplace_back(points[i][0], points[i][1]);
    if (i > 0 && (world.route.centerline[i] - world.route.centerline[i - 1]).norm() < 0.5) {
      return route->Fail("centerline", "points " + std::to_string(i) + " and " +
                                           std::to_string(i + 1) + " are closer than 0.5 m");
    }
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(world.route.width, route->Number("width"));
  if (world.route.width < 2.5 || world.route.width > 4.0) {
    return route->Fail("width", "sidewalks are 2.5-4 m wide");
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(world.route.start_curb_distance,
                             ReadPositive(*route, "start_curb_distance"));
  if (world.route.start_curb_distance >= world.route.width) {
    return route->Fail("start_curb_distance", "must be less than the sidewalk width");
  }
  return Status::Ok();
}

Status ReadCurb(const Object& root, World& world) {
  if (!root.Has("curb")) return Status::Ok();
  Expected<Object> curb = root.Child("curb");
  if (!curb) return curb.error();
  if (Status s = curb->CheckKeys({"side", "height", "width", "colour", "texture", "disguised"});
      !s) {
    return s;
  }
  if (curb->Has("side")) {
    std::string side;
    OMNIGUIDE_ASSIGN_OR_RETURN(side, curb->String("side"));
    const std::optional<CurbSide> parsed = CurbSideFromString(side);
    if (!parsed) return curb->Fail("side", "must be left or right");
    world.curb.side = *parsed;
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(world.curb.height,
                             ReadNonNegativeOr(*curb, "height", world.curb.height));
  if (world.curb.height > 0.5) return curb->Fail("height", "must be in [0, 0.5] m");
  OMNIGUIDE_ASSIGN_OR_RETURN(world.curb.width, ReadNonNegativeOr(*curb, "width", world.curb.width));
  if (world.curb.width <= 0.0 || world.curb.width > 1.0)
    return curb->Fail("width", "must be in (0, 1] m");
  if (curb->Has("colour")) {
    OMNIGUIDE_ASSIGN_OR_RETURN(world.curb.surface.colour, ReadColour(*curb, "colour"));
  }
  double texture = 0.0;
  OMNIGUIDE_ASSIGN_OR_RETURN(texture,
                             ReadNonNegativeOr(*curb, "texture", world.curb.surface.texture));
  if (texture > 1.0) return curb->Fail("texture", "must be in [0, 1]");
  world.curb.surface.texture = static_cast<float>(texture);
  OMNIGUIDE_ASSIGN_OR_RETURN(world.curb.disguised, ReadPairs(*curb, "disguised"));
  for (const auto& [s0, s1] : world.curb.disguised) {
    if (s0 < 0.0 || s1 <= s0)
      return curb->Fail("disguised", "stretches must be [start, end] with 0 <= start < end (m)");
  }
  return Status::Ok();
}

Expected<Presence> ReadPresence(const Object& object) {
  Presence presence;
  if (object.Has("phase")) {
    std::string phase;
    OMNIGUIDE_ASSIGN_OR_RETURN(phase, object.String("phase"));
    if (phase != "guide" && phase != "always") {
      return object.Fail("phase", "must be guide (absent while teaching) or always");
    }
    presence.guide_only = phase == "guide";
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(presence.from_time, object.OptionalNumber("from_time"));
  OMNIGUIDE_ASSIGN_OR_RETURN(presence.from_distance, object.OptionalNumber("from_distance"));
  OMNIGUIDE_ASSIGN_OR_RETURN(presence.duration, object.OptionalNumber("duration"));
  if (presence.from_time && presence.from_distance) {
    return object.Fail("from_time", "give at most one of from_time (s) and from_distance (m)");
  }
  for (const auto& [key, value] :
       {std::pair{"from_time", presence.from_time}, {"from_distance", presence.from_distance}}) {
    if (value && !(*value >= 0.0)) return object.Fail(key, "must be >= 0");
  }
  if (presence.duration && !(*presence.duration > 0.0)) {
    return object.Fail("duration", "must be > 0 s");
  }
  return presence;
}

// `keys` and the keys every guide-time thing shares (ReadPresence's).
std::vector<std::string_view> WithPresenceKeys(std::initializer_list<std::string_view> keys) {
  std::vector<std::string_view> all(keys);
  for (const std::string_view key : {"phase", "from_time", "from_distance", "duration"}) {
    all.push_back(key);
  }
  return all;
}

Expected<Obstacle> ReadObstacle(const Object& object) {
  if (Status s = object.CheckKeys(WithPresenceKeys(
          {"type", "position", "yaw_deg", "size", "radius", "height", "bottom", "colour"}));
      !s) {
    return s.error();
  }
  Obstacle obstacle;
  std::string type;
  OMNIGUIDE_ASSIGN_OR_RETURN(type, object.String("type"));
  if (type == "box") {
    obstacle.type = ObstacleType::kBox;
  } else if (type == "cylinder") {
    obstacle.type = ObstacleType::kCylinder;
  } else if (type == "mat") {
    obstacle.type = ObstacleType::kMat;
  } else if (type == "overhang") {
    obstacle.type = ObstacleType::kOverhang;
  } else {
    return object.Fail("type", "must be box, cylinder, mat or overhang");
  }
  std::vector<double> position;
  if (object.SequenceSize("position") == 3) {
    OMNIGUIDE_ASSIGN_OR_RETURN(position, object.Numbers("position", 3));
    if (std::abs(position[2]) > 1e-9) {
      return object.Fail("position", "obstacle off the ground: z = " + std::to_string(position[2]) +
                                         " m (obstacles stand on the ground, z = 0; an "
                                         "overhang's height is its 'bottom')");
    }
  } else {
    OMNIGUIDE_ASSIGN_OR_RETURN(position, object.Numbers("position", 2));
  }
  obstacle.position = {position[0], position[1]};
  double yaw_deg = 0.0;
  std::optional<double> yaw;
  OMNIGUIDE_ASSIGN_OR_RETURN(yaw, object.OptionalNumber("yaw_deg"));
  yaw_deg = yaw.value_or(0.0);
  obstacle.yaw = DegToRad(yaw_deg);
  if (obstacle.type == ObstacleType::kCylinder) {
    double radius = 0.0, height = 0.0;
    OMNIGUIDE_ASSIGN_OR_RETURN(radius, ReadPositive(object, "radius"));
    OMNIGUIDE_ASSIGN_OR_RETURN(height, ReadPositive(object, "height"));
    obstacle.size = {2 * radius, 2 * radius, height};
  } else {
    const std::size_t dims = obstacle.type == ObstacleType::kMat ? 2 : 3;
    std::vector<double> size;
    OMNIGUIDE_ASSIGN_OR_RETURN(size, object.Numbers("size", dims));
    for (double s : size) {
      if (s <= 0.0) return object.Fail("size", "every dimension must be > 0 m");
    }
    obstacle.size = {size[0], size[1], dims == 3 ? size[2] : 0.01};  // a mat is 1 cm thick
  }
  if (obstacle.type == ObstacleType::kOverhang) {
    OMNIGUIDE_ASSIGN_OR_RETURN(obstacle.bottom, ReadPositive(object, "bottom"));
    if (obstacle.bottom < 1.2 || obstacle.bottom > 2.0) {
      return object.Fail("bottom", "an overhang's underside is 1.2-2.0 m above the sidewalk");
    }
  } else if (object.Has("bottom")) {
    return object.Fail("bottom", "only an overhang has a bottom height (the rest stand on z = 0)");
  }
  if (object.Has("colour")) {
    OMNIGUIDE_ASSIGN_OR_RETURN(obstacle.colour, ReadColour(object, "colour"));
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(obstacle.presence, ReadPresence(object));
  return obstacle;
}

Expected<Pedestrian> ReadPedestrian(const Object& object) {
  if (Status s = object.CheckKeys(
          WithPresenceKeys({"path", "speed", "wait", "height", "body_radius", "colour"}));
      !s) {
    return s.error();
  }
  Pedestrian pedestrian;
  std::vector<std::vector<double>> points;
  OMNIGUIDE_ASSIGN_OR_RETURN(points, object.NumberRows("path", 2));
  if (points.empty()) return object.Fail("path", "needs at least one point");
  for (std::size_t i = 0; i < points.size(); ++i) {
    pedestrian.path.emplace_back(points[i][0], points[i][1]);
    if (i > 0 && (pedestrian.path[i] - pedestrian.path[i - 1]).norm() < 0.05) {
      return object.Fail("path", "points " + std::to_string(i) + " and " + std::to_string(i + 1) +
                                     " are closer than 5 cm");
    }
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(pedestrian.speed,
                             ReadNonNegativeOr(object, "speed", pedestrian.speed));
  if (pedestrian.speed < 0.3 || pedestrian.speed > 2.0) {
    return object.Fail("speed", "a pedestrian walks at 0.3-2.0 m/s");
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(pedestrian.wait, ReadNonNegativeOr(object, "wait", pedestrian.wait));
  OMNIGUIDE_ASSIGN_OR_RETURN(pedestrian.height,
                             ReadNonNegativeOr(object, "height", pedestrian.height));
  if (pedestrian.height < 1.0 || pedestrian.height > 2.1) {
    return object.Fail("height", "must be in [1.0, 2.1] m");
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(pedestrian.body_radius,
                             ReadNonNegativeOr(object, "body_radius", pedestrian.body_radius));
  if (pedestrian.body_radius < 0.1 || pedestrian.body_radius > 0.4) {
    return object.Fail("body_radius", "must be in [0.1, 0.4] m");
  }
  if (object.Has("colour")) {
    OMNIGUIDE_ASSIGN_OR_RETURN(pedestrian.colour, ReadColour(object, "colour"));
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(pedestrian.presence, ReadPresence(object));
  return pedestrian;
}

Status ReadLighting(const Object& root, World& world) {
  if (!root.Has("lighting")) return Status::Ok();
  Expected<Object> lighting = root.Child("lighting");
  if (!lighting) return lighting.error();
  if (Status s = lighting->CheckKeys({"sun", "ambient", "clouds", "glare", "sky"}); !s) return s;
  Lighting& light = world.lighting;
  if (lighting->Has("sun")) {
    Expected<Object> sun = lighting->Child("sun");
    if (!sun) return sun.error();
    if (Status s = sun->CheckKeys({"azimuth_deg", "elevation_deg", "intensity"}); !s) return s;
    double azimuth = 0.0, elevation = 0.0;
    OMNIGUIDE_ASSIGN_OR_RETURN(azimuth, sun->Number("azimuth_deg"));
    OMNIGUIDE_ASSIGN_OR_RETURN(elevation, sun->Number("elevation_deg"));
    if (elevation < 0.0 || elevation > 90.0)
      return sun->Fail("elevation_deg", "must be in [0, 90]");
    light.sun_azimuth = DegToRad(azimuth);
    light.sun_elevation = DegToRad(elevation);
    OMNIGUIDE_ASSIGN_OR_RETURN(
        light.sun_intensity,
        ReadRangeOr(*sun, "intensity", light.sun_intensity, kMaxRelativeRadiance, kRadianceWhy));
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(light.ambient, ReadRangeOr(*lighting, "ambient", light.ambient,
                                                        kMaxRelativeRadiance, kRadianceWhy));
  if (lighting->Has("sky")) {
    OMNIGUIDE_ASSIGN_OR_RETURN(light.sky, ReadColour(*lighting, "sky"));
  }
  if (lighting->Has("clouds")) {
    std::vector<Object> clouds;
    OMNIGUIDE_ASSIGN_OR_RETURN(clouds, lighting->Children("clouds"));
    for (const Object& cloud : clouds) {
      if (Status s = cloud.CheckKeys({"start", "end", "gain", "ramp"}); !s) return s;
      CloudEvent event;
      OMNIGUIDE_ASSIGN_OR_RETURN(event.start, cloud.Number("start"));
      OMNIGUIDE_ASSIGN_OR_RETURN(event.end, cloud.Number("end"));
      if (event.end <= event.start) return cloud.Fail("end", "must be after start");
      OMNIGUIDE_ASSIGN_OR_RETURN(
          event.gain, ReadRangeOr(cloud, "gain", event.gain, kMaxRelativeRadiance, kRadianceWhy));
      OMNIGUIDE_ASSIGN_OR_RETURN(event.ramp, ReadNonNegativeOr(cloud, "ramp", event.ramp));
      light.clouds.push_back(event);
    }
  }
  if (lighting->Has("glare")) {
    Expected<Object> glare = lighting->Child("glare");
    if (!glare) return glare.error();
    if (Status s = glare->CheckKeys(
            {"azimuth_deg", "elevation_deg", "radius_deg", "intensity", "start", "end"});
        !s) {
      return s;
    }
    Glare& g = light.glare;
    g.enabled = true;
    double value = 0.0;
    OMNIGUIDE_ASSIGN_OR_RETURN(value, glare->Number("azimuth_deg"));
    g.azimuth = DegToRad(value);
    OMNIGUIDE_ASSIGN_OR_RETURN(value, glare->Number("elevation_deg"));
    if (value > 0.0 || value < -36.0) {
      return glare->Fail("elevation_deg", "must be in [-36, 0] (seen by Mirror 1)");
    }
    g.elevation = DegToRad(value);
    OMNIGUIDE_ASSIGN_OR_RETURN(value, ReadPositive(*glare, "radius_deg"));
    g.radius = DegToRad(value);
    OMNIGUIDE_ASSIGN_OR_RETURN(g.intensity, ReadRangeOr(*glare, "intensity", g.intensity,
                                                        kMaxRelativeRadiance, kRadianceWhy));
    OMNIGUIDE_ASSIGN_OR_RETURN(g.start, ReadNonNegativeOr(*glare, "start", g.start));
    OMNIGUIDE_ASSIGN_OR_RETURN(g.end, ReadNonNegativeOr(*glare, "end", g.end));
  }
  return Status::Ok();
}

Status ReadFollower(const Object& root, World& world) {
  if (!root.Has("follower")) return Status::Ok();
  Expected<Object> follower = root.Child("follower");
  if (!follower) return follower.error();
  if (Status s = follower->CheckKeys({"enabled", "start_gap", "speed", "pauses", "step_length",
                                      "leg_separation", "shank_diameter", "leg_height", "colour"});
      !s) {
    return s;
  }
  Follower& f = world.follower;
  if (follower->Has("enabled")) {
    std::string enabled;
    OMNIGUIDE_ASSIGN_OR_RETURN(enabled, follower->String("enabled"));
    if (enabled != "true" && enabled != "false")
      return follower->Fail("enabled", "must be true or false");
    f.enabled = enabled == "true";
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(f.start_gap, ReadNonNegativeOr(*follower, "start_gap", f.start_gap));
  OMNIGUIDE_ASSIGN_OR_RETURN(f.speed, ReadPairs(*follower, "speed"));
  for (std::size_t i = 0; i < f.speed.size(); ++i) {
    if (f.speed[i].second < 0.0 || f.speed[i].second > 2.5) {
      return follower->Fail("speed", "walking speeds must be in [0, 2.5] m/s");
    }
    if (i > 0 && f.speed[i].first <= f.speed[i - 1].first) {
      return follower->Fail("speed", "times must increase");
    }
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(f.pauses, ReadPairs(*follower, "pauses"));
  for (const auto& [t0, t1] : f.pauses) {
    if (t1 <= t0)
      return follower->Fail("pauses", "each pause must be [start, end] with end > start");
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(f.step_length,
                             ReadNonNegativeOr(*follower, "step_length", f.step_length));
  OMNIGUIDE_ASSIGN_OR_RETURN(f.leg_separation,
                             ReadNonNegativeOr(*follower, "leg_separation", f.leg_separation));
  OMNIGUIDE_ASSIGN_OR_RETURN(f.shank_diameter,
                             ReadNonNegativeOr(*follower, "shank_diameter", f.shank_diameter));
  OMNIGUIDE_ASSIGN_OR_RETURN(f.leg_height,
                             ReadNonNegativeOr(*follower, "leg_height", f.leg_height));
  if (f.step_length <= 0.0 || f.shank_diameter <= 0.0 || f.leg_height <= 0.0) {
    return follower->Fail("", "step_length, shank_diameter and leg_height must be > 0");
  }
  if (follower->Has("colour")) {
    OMNIGUIDE_ASSIGN_OR_RETURN(f.colour, ReadColour(*follower, "colour"));
  }
  return Status::Ok();
}

Status ReadGuidedPerson(const Object& root, World& world) {
  if (!root.Has("guided_person")) return Status::Ok();
  Expected<Object> person = root.Child("guided_person");
  if (!person) return person.error();
  if (Status s = person->CheckKeys({"speed", "start_gap", "comfort_gap", "acceleration",
                                    "deceleration", "side_speed", "events"});
      !s) {
    return s;
  }
  GuidedPerson& p = world.guided_person;
  OMNIGUIDE_ASSIGN_OR_RETURN(p.speed, ReadNonNegativeOr(*person, "speed", p.speed));
  if (p.speed < 0.3 || p.speed > 2.0) {
    return person->Fail("speed", "preferred walking speed must be in [0.3, 2.0] m/s");
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(p.start_gap, ReadNonNegativeOr(*person, "start_gap", p.start_gap));
  OMNIGUIDE_ASSIGN_OR_RETURN(p.comfort_gap,
                             ReadNonNegativeOr(*person, "comfort_gap", p.comfort_gap));
  if (p.comfort_gap < 0.1 || p.start_gap < p.comfort_gap || p.start_gap > 3.0) {
    return person->Fail("start_gap", "need 0.1 m <= comfort_gap <= start_gap <= 3 m");
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(p.acceleration,
                             ReadNonNegativeOr(*person, "acceleration", p.acceleration));
  OMNIGUIDE_ASSIGN_OR_RETURN(p.deceleration,
                             ReadNonNegativeOr(*person, "deceleration", p.deceleration));
  OMNIGUIDE_ASSIGN_OR_RETURN(p.side_speed, ReadNonNegativeOr(*person, "side_speed", p.side_speed));
  if (p.acceleration <= 0.0 || p.deceleration <= 0.0 || p.side_speed <= 0.0) {
    return person->Fail("", "acceleration, deceleration and side_speed must be > 0");
  }
  if (!person->Has("events")) return Status::Ok();
  std::vector<Object> events;
  OMNIGUIDE_ASSIGN_OR_RETURN(events, person->Children("events"));
  for (const Object& e : events) {
    if (Status s = e.CheckKeys({"at_time", "at_walked", "type", "duration", "speed", "offset"});
        !s) {
      return s;
    }
    PersonEvent event;
    OMNIGUIDE_ASSIGN_OR_RETURN(event.at_time, e.OptionalNumber("at_time"));
    OMNIGUIDE_ASSIGN_OR_RETURN(event.at_walked, e.OptionalNumber("at_walked"));
    if (event.at_time.has_value() == event.at_walked.has_value()) {
      return e.Fail("", "give exactly one of at_time (s) and at_walked (m)");
    }
    if ((event.at_time && *event.at_time < 0.0) || (event.at_walked && *event.at_walked < 0.0)) {
      return e.Fail(event.at_time ? "at_time" : "at_walked", "must be >= 0");
    }
    std::string type;
    OMNIGUIDE_ASSIGN_OR_RETURN(type, e.String("type"));
    if (type == "pause") {
      event.type = PersonEventType::kPause;
    } else if (type == "slow") {
      event.type = PersonEventType::kSlow;
    } else if (type == "step_aside") {
      event.type = PersonEventType::kStepAside;
    } else {
      return e.Fail("type", "unknown event '" + type + "' (pause, slow, step_aside)");
    }
    OMNIGUIDE_ASSIGN_OR_RETURN(event.duration, ReadPositive(e, "duration"));
    OMNIGUIDE_ASSIGN_OR_RETURN(event.speed, ReadNonNegativeOr(e, "speed", event.speed));
    if (event.type == PersonEventType::kSlow && (event.speed < 0.2 || event.speed > 2.0)) {
      return e.Fail("speed", "a slow stretch's speed must be in [0.2, 2.0] m/s");
    }
    OMNIGUIDE_ASSIGN_OR_RETURN(event.offset, ReadNonNegativeOr(e, "offset", event.offset));
    if (event.type == PersonEventType::kStepAside && (event.offset < 0.6 || event.offset > 3.0)) {
      return e.Fail("offset", "stepping aside must be 0.6-3 m (out of the rear sonars' lane)");
    }
    p.events.push_back(event);
  }
  return Status::Ok();
}

Status ReadHands(const Object& root, World& world) {
  if (!root.Has("hands")) return Status::Ok();
  std::vector<Object> hands;
  OMNIGUIDE_ASSIGN_OR_RETURN(hands, root.Children("hands"));
  for (const Object& hand : hands) {
    if (Status s =
            hand.CheckKeys({"start", "at_distance", "after", "duration", "region", "retry_after"});
        !s)
      return s;
    HandEvent event;
    OMNIGUIDE_ASSIGN_OR_RETURN(event.start_time, hand.OptionalNumber("start"));
    OMNIGUIDE_ASSIGN_OR_RETURN(event.start_distance, hand.OptionalNumber("at_distance"));
    OMNIGUIDE_ASSIGN_OR_RETURN(event.after_previous, hand.OptionalNumber("after"));
    if (event.start_time.has_value() + event.start_distance.has_value() +
            event.after_previous.has_value() !=
        1) {
      return hand.Fail("", "give exactly one of start (s), at_distance (m) or after (s)");
    }
    if (event.after_previous && world.hands.empty()) {
      return hand.Fail("after", "the first hand event has no previous one");
    }
    if (event.after_previous && !(*event.after_previous >= 0.0)) {
      return hand.Fail("after", "must be >= 0 s");
    }
    OMNIGUIDE_ASSIGN_OR_RETURN(event.duration, ReadPositive(hand, "duration"));
    std::optional<double> retry_after;
    OMNIGUIDE_ASSIGN_OR_RETURN(retry_after, hand.OptionalNumber("retry_after"));
    if (retry_after) {
      if (!(*retry_after >= 0.0 && *retry_after < 60.0)) {
        return hand.Fail("retry_after", "must be in [0, 60) s (0: never touch again)");
      }
      event.retry_after = *retry_after;
    }
    std::string region;
    OMNIGUIDE_ASSIGN_OR_RETURN(region, hand.String("region"));
    if (region == "up") {
      event.region = HandRegion::kUp;
    } else if (region == "down") {
      event.region = HandRegion::kDown;
    } else if (region == "left") {
      event.region = HandRegion::kLeft;
    } else if (region == "right") {
      event.region = HandRegion::kRight;
    } else if (region == "left_right") {
      event.region = HandRegion::kLeftRight;
    } else {
      return hand.Fail("region", "must be up, down, left, right or left_right");
    }
    world.hands.push_back(event);
  }
  return Status::Ok();
}

Status ReadNoise(const Object& root, World& world) {
  if (!root.Has("noise")) return Status::Ok();
  Expected<Object> noise = root.Child("noise");
  if (!noise) return noise.error();
  if (Status s = noise->CheckKeys({"image_sigma", "sonar_sigma", "sonar_relative_sigma",
                                   "sonar_dropout", "odometry_distance", "odometry_heading"});
      !s) {
    return s;
  }
  Noise& n = world.noise;
  OMNIGUIDE_ASSIGN_OR_RETURN(n.image_sigma,
                             ReadNonNegativeOr(*noise, "image_sigma", n.image_sigma));
  OMNIGUIDE_ASSIGN_OR_RETURN(n.sonar_sigma,
                             ReadNonNegativeOr(*noise, "sonar_sigma", n.sonar_sigma));
  OMNIGUIDE_ASSIGN_OR_RETURN(
      n.sonar_relative_sigma,
      ReadNonNegativeOr(*noise, "sonar_relative_sigma", n.sonar_relative_sigma));
  OMNIGUIDE_ASSIGN_OR_RETURN(n.sonar_dropout,
                             ReadNonNegativeOr(*noise, "sonar_dropout", n.sonar_dropout));
  if (n.sonar_dropout > 1.0) return noise->Fail("sonar_dropout", "is a probability in [0, 1]");
  OMNIGUIDE_ASSIGN_OR_RETURN(n.odometry_distance,
                             ReadNonNegativeOr(*noise, "odometry_distance", n.odometry_distance));
  OMNIGUIDE_ASSIGN_OR_RETURN(n.odometry_heading,
                             ReadNonNegativeOr(*noise, "odometry_heading", n.odometry_heading));
  return Status::Ok();
}

// The start pose must be where the thesis's GCS puts it (§5.2): on the first segment's
// offset line at the following distance from the curb, heading +x.
// faults:. Every key optional; see sim::Faults.
Status ReadFaults(const Object& root, World& world) {
  Expected<Object> faults = root.Child("faults");
  if (!faults) return faults.error();
  if (Status s = faults->CheckKeys({"frames_lost", "odometry_nan", "sonar_silent", "frames_frozen",
                                    "exposure_stuck", "frame_drop_rate", "sonar_spike_rate",
                                    "sonar_spike_range", "sonar_dead", "odometry_jumps",
                                    "lighting_jumps"});
      !s) {
    return s;
  }
  Faults& f = world.faults;
  for (const auto& [key, list] :
       {std::pair{"frames_lost", &f.frames_lost}, std::pair{"odometry_nan", &f.odometry_nan},
        std::pair{"sonar_silent", &f.sonar_silent}, std::pair{"frames_frozen", &f.frames_frozen},
        std::pair{"exposure_stuck", &f.exposure_stuck}}) {
    OMNIGUIDE_ASSIGN_OR_RETURN(*list, ReadPairs(*faults, key));
    for (const auto& [t0, t1] : *list) {
      if (!(t0 >= 0.0 && t1 > t0)) {
        return faults->Fail(key, "each interval must be [start, end] s with 0 <= start < end");
      }
    }
  }
  for (const auto& [key, rate] : {std::pair{"frame_drop_rate", &f.frame_drop_rate},
                                  std::pair{"sonar_spike_rate", &f.sonar_spike_rate}}) {
    OMNIGUIDE_ASSIGN_OR_RETURN(*rate, ReadNonNegativeOr(*faults, key, 0.0));
    if (*rate >= 1.0) return faults->Fail(key, "must be in [0, 1) (a probability)");
  }
  if (faults->Has("sonar_spike_range")) {
    std::vector<double> range;
    OMNIGUIDE_ASSIGN_OR_RETURN(range, faults->Numbers("sonar_spike_range", 2));
    if (!(range[0] > 0.0 && range[1] > range[0] && range[1] <= 5.0)) {
      return faults->Fail("sonar_spike_range", "must be [near, far] m with 0 < near < far <= 5");
    }
    f.sonar_spike_range = {range[0], range[1]};
  }
  if (faults->Has("sonar_dead")) {
    std::vector<double> dead;
    OMNIGUIDE_ASSIGN_OR_RETURN(dead, faults->NumberList("sonar_dead"));
    for (const double d : dead) {
      if (!(d >= 0.0 && d < robot::kSonarCount && d == std::floor(d))) {
        return faults->Fail("sonar_dead", fmt::format("transducer {:g} is not one of 0-{}", d,
                                                      robot::kSonarCount - 1));
      }
      f.sonar_dead.push_back(static_cast<int>(d));
    }
  }
  if (faults->Has("odometry_jumps")) {
    std::vector<Object> jumps;
    OMNIGUIDE_ASSIGN_OR_RETURN(jumps, faults->Children("odometry_jumps"));
    for (const Object& object : jumps) {
      if (Status s = object.CheckKeys({"time", "dx", "dy", "dyaw_deg"}); !s) return s;
      OdometryJump jump;
      OMNIGUIDE_ASSIGN_OR_RETURN(jump.time, ReadNonNegativeOr(object, "time", 0.0));
      std::optional<double> value;
      for (const auto& [key, target, limit] :
           {std::tuple{"dx", &jump.jump.x, 2.0}, std::tuple{"dy", &jump.jump.y, 2.0},
            std::tuple{"dyaw_deg", &jump.jump.yaw, 90.0}}) {
        OMNIGUIDE_ASSIGN_OR_RETURN(value, object.OptionalNumber(key));
        if (value && std::abs(*value) > limit) {
          return object.Fail(key,
                             fmt::format("must be within +-{:g} (a slip, not a teleport)", limit));
        }
        *target = value.value_or(0.0);
      }
      jump.jump.yaw = DegToRad(jump.jump.yaw);
      f.odometry_jumps.push_back(jump);
    }
  }
  if (faults->Has("lighting_jumps")) {
    std::vector<Object> jumps;
    OMNIGUIDE_ASSIGN_OR_RETURN(jumps, faults->Children("lighting_jumps"));
    for (const Object& object : jumps) {
      if (Status s = object.CheckKeys({"start", "end", "gain"}); !s) return s;
      CloudEvent step;
      step.ramp = 0.0;
      OMNIGUIDE_ASSIGN_OR_RETURN(step.start, object.Number("start"));
      OMNIGUIDE_ASSIGN_OR_RETURN(step.end, object.Number("end"));
      if (!(step.start >= 0.0 && step.end > step.start)) {
        return object.Fail("end", "must be after start (s, start >= 0)");
      }
      OMNIGUIDE_ASSIGN_OR_RETURN(
          step.gain, ReadRangeOr(object, "gain", step.gain, kMaxRelativeRadiance, kRadianceWhy));
      f.lighting_jumps.push_back(step);
      world.lighting.clouds.push_back(step);
    }
  }
  return Status::Ok();
}

Status CheckStartPose(const Object& root, const World& world) {
  const Eigen::Vector2d a = world.route.centerline[0], b = world.route.centerline[1];
  const Eigen::Vector2d direction = (b - a).normalized();
  if (std::abs(std::atan2(direction.y(), direction.x())) > DegToRad(0.5)) {
    return root.Fail("route",
                     "the first centerline segment must point along +x (the robot "
                     "starts at (0, 0) heading +x)");
  }
  const Eigen::Vector2d left(-direction.y(), direction.x());
  const double along = (-a).dot(direction);
  const double lateral = (-a).dot(left);  // of the origin, left of the centreline positive
  const double half = 0.5 * world.route.width;
  const double expected = world.curb.side == CurbSide::kRight
                              ? -half + world.route.start_curb_distance
                              : half - world.route.start_curb_distance;
  if (along < 0.0 || along > (b - a).norm()) {
    return root.Fail("route", "the start (0, 0) must lie beside the first centerline segment");
  }
  if (std::abs(lateral - expected) > 0.02) {
    return root.Fail("route", "the start (0, 0) is " + std::to_string(lateral) +
                                  " m left of the centerline; with width " +
                                  std::to_string(world.route.width) + " and start_curb_distance " +
                                  std::to_string(world.route.start_curb_distance) + " it must be " +
                                  std::to_string(expected) + " m (shift the centerline's y)");
  }
  return Status::Ok();
}

Expected<World> ReadWorld(const Object& root) {
  if (Status s =
          root.CheckKeys({"version", "name", "seed", "route", "curb", "sidewalk", "road",
                          "planting", "obstacles", "pedestrians", "markers", "lighting", "follower",
                          "guided_person", "hands", "noise", "drift_cm", "faults"});
      !s) {
    return s.error();
  }
  int version = 0;
  OMNIGUIDE_ASSIGN_OR_RETURN(version, root.Integer("version"));
  if (version != kWorldFileVersion) {
    return root.Fail("version", "unsupported version " + std::to_string(version) +
                                    " (this build reads version 1)");
  }
  World world;
  if (root.Has("name")) {
    OMNIGUIDE_ASSIGN_OR_RETURN(world.name, root.String("name"));
  }
  if (root.Has("seed")) {
    int seed = 0;
    OMNIGUIDE_ASSIGN_OR_RETURN(seed, root.Integer("seed"));
    if (seed < 0) return root.Fail("seed", "must be >= 0");
    world.seed = static_cast<std::uint64_t>(seed);
  }
  if (Status s = ReadRoute(root, world); !s) return s.error();
  if (Status s = ReadCurb(root, world); !s) return s.error();
  OMNIGUIDE_ASSIGN_OR_RETURN(world.sidewalk, ReadSurface(root, "sidewalk", world.sidewalk));
  OMNIGUIDE_ASSIGN_OR_RETURN(world.road, ReadSurface(root, "road", world.road));
  OMNIGUIDE_ASSIGN_OR_RETURN(world.planting, ReadSurface(root, "planting", world.planting));
  if (root.Has("obstacles")) {
    std::vector<Object> obstacles;
    OMNIGUIDE_ASSIGN_OR_RETURN(obstacles, root.Children("obstacles"));
    for (const Object& object : obstacles) {
      Obstacle obstacle;
      OMNIGUIDE_ASSIGN_OR_RETURN(obstacle, ReadObstacle(object));
      world.obstacles.push_back(obstacle);
    }
  }
  if (root.Has("pedestrians")) {
    std::vector<Object> pedestrians;
    OMNIGUIDE_ASSIGN_OR_RETURN(pedestrians, root.Children("pedestrians"));
    for (const Object& object : pedestrians) {
      Pedestrian pedestrian;
      OMNIGUIDE_ASSIGN_OR_RETURN(pedestrian, ReadPedestrian(object));
      world.pedestrians.push_back(pedestrian);
    }
  }
  if (root.Has("markers")) {
    std::vector<Object> markers;
    OMNIGUIDE_ASSIGN_OR_RETURN(markers, root.Children("markers"));
    for (const Object& object : markers) {
      if (Status s = object.CheckKeys({"position", "radius", "colour"}); !s) return s.error();
      Marker marker;
      std::vector<double> p;
      OMNIGUIDE_ASSIGN_OR_RETURN(p, object.Numbers("position", 3));
      marker.position = {p[0], p[1], p[2]};
      OMNIGUIDE_ASSIGN_OR_RETURN(marker.radius, ReadPositive(object, "radius"));
      if (object.Has("colour")) {
        OMNIGUIDE_ASSIGN_OR_RETURN(marker.colour, ReadColour(object, "colour"));
      }
      world.markers.push_back(marker);
    }
  }
  if (Status s = ReadLighting(root, world); !s) return s.error();
  if (Status s = ReadFollower(root, world); !s) return s.error();
  if (Status s = ReadGuidedPerson(root, world); !s) return s.error();
  if (Status s = ReadHands(root, world); !s) return s.error();
  if (Status s = ReadNoise(root, world); !s) return s.error();
  if (root.Has("drift_cm")) {
    Expected<std::vector<double>> drift = root.NumberList("drift_cm");
    if (!drift) return drift.error();
    if (drift->empty() || drift->size() > 6)
      return root.Fail("drift_cm", "needs 1 to 6 coefficients");
    world.drift.coefficients_cm = *drift;
  }
  if (root.Has("faults")) {
    if (Status s = ReadFaults(root, world); !s) return s.error();
  }
  if (Status s = CheckStartPose(root, world); !s) return s.error();
  return world;
}

}  // namespace

Expected<World> ParseWorldYaml(const std::string& text, const std::string& source) {
  Expected<YAML::Node> node = yaml::Parse(text, source);
  if (!node) return node.error();
  if (!node->IsMap()) return Error::InvalidInput(source + ": expected a YAML mapping at the top");
  return ReadWorld(Object(*node, source, ""));
}

Expected<World> LoadWorldYaml(const std::filesystem::path& path) {
  Expected<std::string> text = ReadFile(path);
  if (!text) return text.error();
  return ParseWorldYaml(*text, path.string());
}

}  // namespace omniguide::sim
