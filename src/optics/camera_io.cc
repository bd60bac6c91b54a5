#include "omniguide/optics/camera_io.h"

#include <cstdio>
#include <sstream>

#include "core/strict_yaml.h"
#include "omniguide/core/text_io.h"
#include "omniguide/core/units.h"

namespace omniguide::optics {
namespace {

constexpr int kCameraFileVersion = 1;

Expected<MirrorShape> ReadMirror(const yaml::Object& root, std::string_view key) {
  Expected<yaml::Object> object = root.Child(key);
  if (!object) return object.error();
  if (Status status = object->CheckKeys({"a", "b", "rim_radius"}); !status) return status.error();
  MirrorShape shape;
  OMNIGUIDE_ASSIGN_OR_RETURN(shape.a, object->Number("a"));
  OMNIGUIDE_ASSIGN_OR_RETURN(shape.b, object->Number("b"));
  OMNIGUIDE_ASSIGN_OR_RETURN(shape.rim_radius, object->OptionalNumber("rim_radius"));
  if (shape.a <= 0.0) return object->Fail("a", "must be > 0 (m)");
  if (shape.b <= 0.0) return object->Fail("b", "must be > 0 (m)");
  if (shape.rim_radius && *shape.rim_radius <= 0.0)
    return object->Fail("rim_radius", "must be > 0 (m)");
  return shape;
}

Expected<MirrorAlignment> ReadAlignment(const yaml::Object& parent, std::string_view key) {
  MirrorAlignment alignment;
  if (!parent.Has(key)) return alignment;
  Expected<yaml::Object> object = parent.Child(key);
  if (!object) return object.error();
  if (Status status =
          object->CheckKeys({"lateral_offset", "axial_offset", "tilt_deg", "tilt_azimuth_deg"});
      !status) {
    return status.error();
  }
  if (object->Has("lateral_offset")) {
    std::vector<double> lateral;
    OMNIGUIDE_ASSIGN_OR_RETURN(lateral, object->Numbers("lateral_offset", 2));
    alignment.lateral_offset = {lateral[0], lateral[1]};
  }
  std::optional<double> axial, tilt_deg, azimuth_deg;
  OMNIGUIDE_ASSIGN_OR_RETURN(axial, object->OptionalNumber("axial_offset"));
  OMNIGUIDE_ASSIGN_OR_RETURN(tilt_deg, object->OptionalNumber("tilt_deg"));
  OMNIGUIDE_ASSIGN_OR_RETURN(azimuth_deg, object->OptionalNumber("tilt_azimuth_deg"));
  alignment.axial_offset = axial.value_or(0.0);
  if (tilt_deg && (*tilt_deg < 0.0 || *tilt_deg > 5.0)) {
    return object->Fail("tilt_deg", "must be in [0, 5] (a larger tilt is another camera)");
  }
  alignment.tilt = DegToRad(tilt_deg.value_or(0.0));
  alignment.tilt_azimuth = DegToRad(azimuth_deg.value_or(0.0));
  return alignment;
}

// The optional `as_built` block: how the built camera differs from the design.
Expected<AsBuilt> ReadAsBuilt(const yaml::Object& root) {
  AsBuilt built;
  if (!root.Has("as_built")) return built;
  Expected<yaml::Object> object = root.Child("as_built");
  if (!object) return object.error();
  if (Status status = object->CheckKeys(
          {"principal_point_offset_px", "focal_length_error", "mirror1", "mirror2"});
      !status) {
    return status.error();
  }
  if (object->Has("principal_point_offset_px")) {
    std::vector<double> offset;
    OMNIGUIDE_ASSIGN_OR_RETURN(offset, object->Numbers("principal_point_offset_px", 2));
    built.principal_point_offset = {offset[0], offset[1]};
  }
  std::optional<double> focal_error;
  OMNIGUIDE_ASSIGN_OR_RETURN(focal_error, object->OptionalNumber("focal_length_error"));
  built.focal_length_error = focal_error.value_or(0.0);
  if (std::abs(built.focal_length_error) > 0.2) {
    return object->Fail("focal_length_error", "must be in [-0.2, 0.2] (relative)");
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(built.mirror1, ReadAlignment(*object, "mirror1"));
  OMNIGUIDE_ASSIGN_OR_RETURN(built.mirror2, ReadAlignment(*object, "mirror2"));
  return built;
}

Expected<TwoMirrorCameraConfig> ReadConfig(const yaml::Object& root) {
  if (Status status =
          root.CheckKeys({"version", "name", "image", "focal_length_px", "principal_point",
                          "mirror1", "mirror2", "camera_body", "mount", "as_built"});
      !status) {
    return status.error();
  }
  int version = 0;
  OMNIGUIDE_ASSIGN_OR_RETURN(version, root.Integer("version"));
  if (version != kCameraFileVersion) {
    return root.Fail("version", "unsupported version " + std::to_string(version) +
                                    " (this build reads version 1)");
  }
  if (root.Has("name")) {
    if (Expected<std::string> name = root.String("name"); !name) return name.error();
  }
  TwoMirrorCameraConfig config;
  Expected<yaml::Object> image = root.Child("image");
  if (!image) return image.error();
  if (Status status = image->CheckKeys({"width", "height"}); !status) return status.error();
  OMNIGUIDE_ASSIGN_OR_RETURN(config.width, image->Integer("width"));
  OMNIGUIDE_ASSIGN_OR_RETURN(config.height, image->Integer("height"));
  if (config.width < 16) return image->Fail("width", "must be at least 16 px");
  if (config.height < 16) return image->Fail("height", "must be at least 16 px");
  OMNIGUIDE_ASSIGN_OR_RETURN(config.focal_length_px, root.Number("focal_length_px"));
  if (config.focal_length_px <= 0.0) return root.Fail("focal_length_px", "must be > 0 (px)");
  std::vector<double> pp;
  OMNIGUIDE_ASSIGN_OR_RETURN(pp, root.Numbers("principal_point", 2));
  config.principal_point = {pp[0], pp[1]};
  if (pp[0] < 0.0 || pp[1] < 0.0 || pp[0] > config.width - 1.0 || pp[1] > config.height - 1.0) {
    return root.Fail("principal_point", "lies outside the " + std::to_string(config.width) + "x" +
                                            std::to_string(config.height) + " image");
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(config.mirror1, ReadMirror(root, "mirror1"));
  OMNIGUIDE_ASSIGN_OR_RETURN(config.mirror2, ReadMirror(root, "mirror2"));
  if (root.Has("camera_body")) {
    Expected<yaml::Object> body = root.Child("camera_body");
    if (!body) return body.error();
    if (Status status = body->CheckKeys({"radius", "length"}); !status) return status.error();
    OMNIGUIDE_ASSIGN_OR_RETURN(config.body.radius, body->Number("radius"));
    OMNIGUIDE_ASSIGN_OR_RETURN(config.body.length, body->Number("length"));
    if (config.body.radius < 0.0) return body->Fail("radius", "must be >= 0 (m)");
    if (config.body.length < 0.0) return body->Fail("length", "must be >= 0 (m)");
  }
  if (root.Has("mount")) {
    Expected<yaml::Object> mount = root.Child("mount");
    if (!mount) return mount.error();
    if (Status status = mount->CheckKeys({"position", "tilt_deg", "yaw_deg", "roll_deg"});
        !status) {
      return status.error();
    }
    std::vector<double> position;
    OMNIGUIDE_ASSIGN_OR_RETURN(position, mount->Numbers("position", 3));
    config.mount.position_base = {position[0], position[1], position[2]};
    double tilt_deg = 0.0;
    OMNIGUIDE_ASSIGN_OR_RETURN(tilt_deg, mount->Number("tilt_deg"));
    if (tilt_deg < -90.0 || tilt_deg > 90.0) return mount->Fail("tilt_deg", "must be in [-90, 90]");
    config.mount.tilt = DegToRad(tilt_deg);
    std::optional<double> yaw_deg, roll_deg;
    OMNIGUIDE_ASSIGN_OR_RETURN(yaw_deg, mount->OptionalNumber("yaw_deg"));
    OMNIGUIDE_ASSIGN_OR_RETURN(roll_deg, mount->OptionalNumber("roll_deg"));
    config.mount.yaw = DegToRad(yaw_deg.value_or(0.0));
    config.mount.roll = DegToRad(roll_deg.value_or(0.0));
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(config.as_built, ReadAsBuilt(root));
  return config;
}

std::string Num(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.10g", value);
  return buffer;
}

}  // namespace

Expected<TwoMirrorCamera> ParseCameraYaml(const std::string& text, const std::string& source) {
  Expected<YAML::Node> node = yaml::Parse(text, source);
  if (!node) return node.error();
  if (!node->IsMap()) return Error::InvalidInput(source + ": expected a YAML mapping at the top");
  Expected<TwoMirrorCameraConfig> config = ReadConfig(yaml::Object(*node, source, ""));
  if (!config) return config.error();
  Expected<TwoMirrorCamera> camera = TwoMirrorCamera::Create(*config);
  if (!camera) return Error::InvalidInput(source + ": " + camera.error().message);
  return camera;
}

Expected<TwoMirrorCamera> LoadCameraYaml(const std::filesystem::path& path) {
  Expected<std::string> text = ReadFile(path);
  if (!text) return text.error();
  return ParseCameraYaml(*text, path.string());
}

std::string ToCameraYaml(const TwoMirrorCameraConfig& config, const std::string& comment) {
  std::ostringstream out;
  if (!comment.empty()) {
    std::istringstream lines(comment);
    for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  }
  const auto mirror = [](const MirrorShape& shape) {
    std::string text = "{a: " + Num(shape.a) + ", b: " + Num(shape.b);
    if (shape.rim_radius) text += ", rim_radius: " + Num(*shape.rim_radius);
    return text + "}";
  };
  out << "version: " << kCameraFileVersion << "\n"
      << "image: {width: " << config.width << ", height: " << config.height << "}  # px\n"
      << "focal_length_px: " << Num(config.focal_length_px) << "\n"
      << "principal_point: [" << Num(config.principal_point.x()) << ", "
      << Num(config.principal_point.y()) << "]  # px\n"
      << "mirror1: " << mirror(config.mirror1) << "  # m\n"
      << "mirror2: " << mirror(config.mirror2) << "  # m\n"
      << "camera_body: {radius: " << Num(config.body.radius)
      << ", length: " << Num(config.body.length) << "}  # m\n"
      << "mount:\n"
      << "  position: [" << Num(config.mount.position_base.x()) << ", "
      << Num(config.mount.position_base.y()) << ", " << Num(config.mount.position_base.z())
      << "]  # O1 in the base frame (m)\n"
      << "  tilt_deg: " << Num(RadToDeg(config.mount.tilt)) << "\n"
      << "  yaw_deg: " << Num(RadToDeg(config.mount.yaw)) << "\n"
      << "  roll_deg: " << Num(RadToDeg(config.mount.roll)) << "\n";
  const AsBuilt& built = config.as_built;
  if (!built.IsNominal()) {
    const auto alignment = [](const MirrorAlignment& a) {
      return "{lateral_offset: [" + Num(a.lateral_offset.x()) + ", " + Num(a.lateral_offset.y()) +
             "], axial_offset: " + Num(a.axial_offset) + ", tilt_deg: " + Num(RadToDeg(a.tilt)) +
             ", tilt_azimuth_deg: " + Num(RadToDeg(a.tilt_azimuth)) + "}";
    };
    out << "as_built:  # how the built camera differs from the design (m, deg, px)\n"
        << "  principal_point_offset_px: [" << Num(built.principal_point_offset.x()) << ", "
        << Num(built.principal_point_offset.y()) << "]\n"
        << "  focal_length_error: " << Num(built.focal_length_error) << "\n"
        << "  mirror1: " << alignment(built.mirror1) << "\n"
        << "  mirror2: " << alignment(built.mirror2) << "\n";
  }
  return out.str();
}

}  // namespace omniguide::optics
