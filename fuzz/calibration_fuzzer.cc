// calibration.yaml: parsed and validated; one the reader accepts is then applied to the
// shipped camera, as `--calibration` does.
#include "fuzz/fuzz_support.h"
#include "omniguide/calib/calibration_io.h"

using namespace omniguide;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Expected<calib::CameraCalibration> calibration =
      calib::ParseCalibrationYaml(fuzz::AsText(data, size), "fuzz.yaml");
  if (!calibration) return 0;
  (void)calib::ApplyCalibration(fuzz::ShippedCamera(1), *calibration, "fuzz.yaml");
  return 0;
}
