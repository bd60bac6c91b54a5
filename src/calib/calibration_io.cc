#include "omniguide/calib/calibration_io.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/strict_yaml.h"
#include "omniguide/core/text_io.h"
#include "omniguide/core/units.h"

namespace omniguide::calib {
namespace {

constexpr int kCalibrationFileVersion = 1;

std::string Num(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.12g", value);
  return buffer;
}

std::string Alignment(const optics::MirrorAlignment& a) {
  return "{lateral_offset: [" + Num(a.lateral_offset.x()) + ", " + Num(a.lateral_offset.y()) +
         "], axial_offset: " + Num(a.axial_offset) + ", tilt_deg: " + Num(RadToDeg(a.tilt)) +
         ", tilt_azimuth_deg: " + Num(RadToDeg(a.tilt_azimuth)) + "}";
}

Expected<optics::MirrorShape> ReadShape(const yaml::Object& parent, std::string_view key) {
  OMNIGUIDE_ASSIGN_OR_RETURN(const yaml::Object object, parent.Child(key));
  if (Status s = object.CheckKeys({"a", "b"}); !s) return s.error();
  optics::MirrorShape shape;
  OMNIGUIDE_ASSIGN_OR_RETURN(shape.a, object.Number("a"));
  OMNIGUIDE_ASSIGN_OR_RETURN(shape.b, object.Number("b"));
  if (!(shape.a > 0.0)) return object.Fail("a", "must be > 0 (m)");
  if (!(shape.b > 0.0)) return object.Fail("b", "must be > 0 (m)");
  return shape;
}

Expected<optics::MirrorAlignment> ReadAlignment(const yaml::Object& parent, std::string_view key) {
  OMNIGUIDE_ASSIGN_OR_RETURN(const yaml::Object object, parent.Child(key));
  if (Status s =
          object.CheckKeys({"lateral_offset", "axial_offset", "tilt_deg", "tilt_azimuth_deg"});
      !s) {
    return s.error();
  }
  optics::MirrorAlignment a;
  OMNIGUIDE_ASSIGN_OR_RETURN(const std::vector<double> lateral,
                             object.Numbers("lateral_offset", 2));
  a.lateral_offset = {lateral[0], lateral[1]};
  OMNIGUIDE_ASSIGN_OR_RETURN(a.axial_offset, object.Number("axial_offset"));
  OMNIGUIDE_ASSIGN_OR_RETURN(const double tilt_deg, object.Number("tilt_deg"));
  OMNIGUIDE_ASSIGN_OR_RETURN(const double azimuth_deg, object.Number("tilt_azimuth_deg"));
  if (tilt_deg < 0.0 || tilt_deg > 5.0) return object.Fail("tilt_deg", "must be in [0, 5]");
  a.tilt = DegToRad(tilt_deg);
  a.tilt_azimuth = DegToRad(azimuth_deg);
  return a;
}

Expected<MirrorPanoMapping> ReadPanoMirror(const yaml::Object& parent, std::string_view key) {
  OMNIGUIDE_ASSIGN_OR_RETURN(const yaml::Object object, parent.Child(key));
  if (Status s = object.CheckKeys({"centre", "f_r", "elevation_range_deg", "table_step_px",
                                   "landmarks", "rms_radial_px", "rms_tangential_px"});
      !s) {
    return s.error();
  }
  MirrorPanoMapping m;
  OMNIGUIDE_ASSIGN_OR_RETURN(const std::vector<double> centre, object.Numbers("centre", 2));
  m.centre = {centre[0], centre[1]};
  OMNIGUIDE_ASSIGN_OR_RETURN(m.f_r.coefficients, object.NumberList("f_r"));
  if (m.f_r.coefficients.size() < 2 || m.f_r.coefficients.size() > 10) {
    return object.Fail("f_r", "needs 2 to 10 coefficients (a0 … a_k)");
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(const std::vector<double> range,
                             object.Numbers("elevation_range_deg", 2));
  if (!(range[0] < range[1]) || range[0] < -90.0 || range[1] > 90.0) {
    return object.Fail("elevation_range_deg", "must be [low, high] within [-90, 90]");
  }
  m.elevation_min = DegToRad(range[0]);
  m.elevation_max = DegToRad(range[1]);
  OMNIGUIDE_ASSIGN_OR_RETURN(m.table_step_px, object.Number("table_step_px"));
  if (!(m.table_step_px > 0.0) || m.table_step_px > 10.0) {
    return object.Fail("table_step_px", "must be in (0, 10] px");
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(m.landmarks, object.Integer("landmarks"));
  OMNIGUIDE_ASSIGN_OR_RETURN(m.rms_radial_px, object.Number("rms_radial_px"));
  OMNIGUIDE_ASSIGN_OR_RETURN(m.rms_tangential_px, object.Number("rms_tangential_px"));
  if (Status s = BuildElevationTable(m, object.source() + ": pano_mapping." + std::string(key));
      !s) {
    return s.error();
  }
  return m;
}

Expected<CameraCalibration> Read(const yaml::Object& root) {
  if (Status s = root.CheckKeys({"version", "method", "image", "design", "model", "pano_mapping"});
      !s) {
    return s.error();
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(const int version, root.Integer("version"));
  if (version != kCalibrationFileVersion) {
    return root.Fail("version", "unsupported version " + std::to_string(version) +
                                    " (this build reads version 1)");
  }
  CameraCalibration c;
  OMNIGUIDE_ASSIGN_OR_RETURN(const std::string method, root.String("method"));
  if (method == "model") {
    c.method = CalibrationMethod::kModel;
  } else if (method == "pano-mapping") {
    c.method = CalibrationMethod::kPanoMapping;
  } else {
    return root.Fail("method", "must be model or pano-mapping, got '" + method + "'");
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(const yaml::Object image, root.Child("image"));
  if (Status s = image.CheckKeys({"width", "height"}); !s) return s.error();
  OMNIGUIDE_ASSIGN_OR_RETURN(c.width, image.Integer("width"));
  OMNIGUIDE_ASSIGN_OR_RETURN(c.height, image.Integer("height"));
  if (c.width < 16) return image.Fail("width", "must be at least 16 px");
  if (c.height < 16) return image.Fail("height", "must be at least 16 px");
  OMNIGUIDE_ASSIGN_OR_RETURN(const yaml::Object design, root.Child("design"));
  if (Status s = design.CheckKeys({"mirror1", "mirror2"}); !s) return s.error();
  OMNIGUIDE_ASSIGN_OR_RETURN(c.mirror1, ReadShape(design, "mirror1"));
  OMNIGUIDE_ASSIGN_OR_RETURN(c.mirror2, ReadShape(design, "mirror2"));
  if (c.method == CalibrationMethod::kModel) {
    if (root.Has("pano_mapping"))
      return root.Fail("pano_mapping", "belongs to method pano-mapping");
    OMNIGUIDE_ASSIGN_OR_RETURN(const yaml::Object model, root.Child("model"));
    if (Status s =
            model.CheckKeys({"focal_length_px", "principal_point", "mirror1", "mirror2", "sigma"});
        !s) {
      return s.error();
    }
    optics::TwoMirrorCameraConfig config;
    config.width = c.width;
    config.height = c.height;
    config.mirror1 = c.mirror1;
    config.mirror2 = c.mirror2;
    OMNIGUIDE_ASSIGN_OR_RETURN(config.focal_length_px, model.Number("focal_length_px"));
    if (!(config.focal_length_px > 0.0)) return model.Fail("focal_length_px", "must be > 0 (px)");
    OMNIGUIDE_ASSIGN_OR_RETURN(const std::vector<double> pp, model.Numbers("principal_point", 2));
    config.principal_point = {pp[0], pp[1]};
    OMNIGUIDE_ASSIGN_OR_RETURN(config.as_built.mirror1, ReadAlignment(model, "mirror1"));
    OMNIGUIDE_ASSIGN_OR_RETURN(config.as_built.mirror2, ReadAlignment(model, "mirror2"));
    if (Expected<optics::TwoMirrorCamera> camera = optics::TwoMirrorCamera::Create(config);
        !camera) {
      return model.Fail("", camera.error().message);
    }
    c.model = config;
    if (model.Has("sigma")) {
      OMNIGUIDE_ASSIGN_OR_RETURN(const std::vector<double> sigma,
                                 model.Numbers("sigma", kTwoMirrorParameterCount));
      Eigen::Matrix<double, kTwoMirrorParameterCount, 1> s;
      for (int k = 0; k < kTwoMirrorParameterCount; ++k) {
        if (sigma[k] < 0.0) return model.Fail("sigma", "must be >= 0");
        s(k) = sigma[k];
      }
      c.model_sigma = s;
    }
  } else {
    if (root.Has("model")) return root.Fail("model", "belongs to method model");
    OMNIGUIDE_ASSIGN_OR_RETURN(const yaml::Object pano, root.Child("pano_mapping"));
    if (Status s = pano.CheckKeys({"baseline", "mirror1", "mirror2"}); !s) return s.error();
    PanoMapping mapping;
    OMNIGUIDE_ASSIGN_OR_RETURN(mapping.baseline, pano.Number("baseline"));
    if (!(mapping.baseline > 0.0)) return pano.Fail("baseline", "must be > 0 (m)");
    for (int k = 0; k < 2; ++k) {
      OMNIGUIDE_ASSIGN_OR_RETURN(mapping.mirror[k], ReadPanoMirror(pano, kMirrorKeys[k]));
    }
    c.pano_mapping = std::move(mapping);
  }
  return c;
}

}  // namespace

const char* ToString(CalibrationMethod method) {
  return method == CalibrationMethod::kModel ? "model" : "pano-mapping";
}

std::string ToCalibrationYaml(const CameraCalibration& c, const std::string& comment) {
  std::ostringstream out;
  if (!comment.empty()) {
    std::istringstream lines(comment);
    for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  }
  out << "version: " << kCalibrationFileVersion << "\n"
      << "method: " << ToString(c.method) << "\n"
      << "image: {width: " << c.width << ", height: " << c.height << "}  # px\n"
      << "design: {mirror1: {a: " << Num(c.mirror1.a) << ", b: " << Num(c.mirror1.b)
      << "}, mirror2: {a: " << Num(c.mirror2.a) << ", b: " << Num(c.mirror2.b) << "}}  # m\n";
  if (c.model) {
    const optics::TwoMirrorCameraConfig& m = *c.model;
    const Eigen::Matrix<double, kTwoMirrorParameterCount, 1> p = ToParameterVector(m);
    out << "model:  # the camera as built: lens and each mirror's pose (m, deg, px)\n"
        << "  focal_length_px: " << Num(p(0)) << "\n"
        << "  principal_point: [" << Num(p(1)) << ", " << Num(p(2)) << "]\n"
        << "  mirror1: " << Alignment(m.as_built.mirror1) << "\n"
        << "  mirror2: " << Alignment(m.as_built.mirror2) << "\n";
    if (c.model_sigma) {
      out << "  # 1-sigma of f, cx, cy (px), then per mirror lateral x, y, axial (m), tilt x, y "
             "(rad)\n  sigma: [";
      for (int k = 0; k < kTwoMirrorParameterCount; ++k) {
        out << (k ? ", " : "") << Num((*c.model_sigma)(k));
      }
      out << "]\n";
    }
  }
  if (c.pano_mapping) {
    out << "pano_mapping:  # Alg. 4.2: r = f_r(alpha) (px, alpha in rad), Table 4.3 order\n"
        << "  baseline: " << Num(c.pano_mapping->baseline) << "\n";
    for (int k = 0; k < 2; ++k) {
      const MirrorPanoMapping& m = c.pano_mapping->mirror[k];
      out << "  " << kMirrorKeys[k] << ":\n"
          << "    centre: [" << Num(m.centre.x()) << ", " << Num(m.centre.y()) << "]\n"
          << "    f_r: [";
      for (std::size_t i = 0; i < m.f_r.coefficients.size(); ++i) {
        out << (i ? ", " : "") << Num(m.f_r.coefficients[i]);
      }
      out << "]\n"
          << "    elevation_range_deg: [" << Num(RadToDeg(m.elevation_min)) << ", "
          << Num(RadToDeg(m.elevation_max)) << "]\n"
          << "    table_step_px: " << Num(m.table_step_px) << "\n"
          << "    landmarks: " << m.landmarks << "\n"
          << "    rms_radial_px: " << Num(m.rms_radial_px) << "\n"
          << "    rms_tangential_px: " << Num(m.rms_tangential_px) << "\n";
    }
  }
  return out.str();
}

Expected<CameraCalibration> ParseCalibrationYaml(const std::string& text,
                                                 const std::string& source) {
  Expected<YAML::Node> node = yaml::Parse(text, source);
  if (!node) return node.error();
  if (!node->IsMap()) return Error::InvalidInput(source + ": expected a YAML mapping at the top");
  return Read(yaml::Object(*node, source, ""));
}

Expected<CameraCalibration> LoadCalibrationYaml(const std::filesystem::path& path) {
  Expected<std::string> text = ReadFile(path);
  if (!text) return text.error();
  return ParseCalibrationYaml(*text, path.string());
}

Status SaveCalibrationYaml(const std::filesystem::path& path, const CameraCalibration& calibration,
                           const std::string& comment) {
  return WriteFileAtomically(path, ToCalibrationYaml(calibration, comment));
}

Expected<optics::TwoMirrorCamera> ApplyCalibration(const optics::TwoMirrorCamera& design,
                                                   const CameraCalibration& calibration,
                                                   const std::string& source) {
  const optics::TwoMirrorCameraConfig& d = design.config();
  if (calibration.width != d.width || calibration.height != d.height) {
    return Error::InvalidInput(source + ": the calibration is for " +
                               std::to_string(calibration.width) + "x" +
                               std::to_string(calibration.height) + " images, the camera makes " +
                               std::to_string(d.width) + "x" + std::to_string(d.height));
  }
  const auto same = [](const optics::MirrorShape& a, const optics::MirrorShape& b) {
    return std::abs(a.a - b.a) <= 1e-9 && std::abs(a.b - b.b) <= 1e-9;
  };
  if (!same(calibration.mirror1, d.mirror1) || !same(calibration.mirror2, d.mirror2)) {
    return Error::InvalidInput(source +
                               ": the calibration was made for other mirrors (design "
                               "mirror1 a, b = " +
                               Num(calibration.mirror1.a) + ", " + Num(calibration.mirror1.b) +
                               " m) than the camera's");
  }
  if (calibration.method != CalibrationMethod::kModel || !calibration.model) {
    return Error::InvalidInput(source +
                               ": a pano-mapping calibration locates landmarks but gives "
                               "the perception no camera model; calibrate with --method model");
  }
  optics::TwoMirrorCameraConfig config = d;
  const optics::TwoMirrorCameraConfig& m = *calibration.model;
  config.as_built = optics::AsBuilt();
  const Eigen::Matrix<double, kTwoMirrorParameterCount, 1> p = ToParameterVector(m);
  config.as_built.focal_length_error = p(0) / d.focal_length_px - 1.0;
  config.as_built.principal_point_offset = p.segment<2>(1) - d.principal_point;
  config.as_built.mirror1 = m.as_built.mirror1;
  config.as_built.mirror2 = m.as_built.mirror2;
  Expected<optics::TwoMirrorCamera> camera = optics::TwoMirrorCamera::Create(config);
  if (!camera) return Error::InvalidInput(source + ": " + camera.error().message);
  return camera;
}

}  // namespace omniguide::calib
