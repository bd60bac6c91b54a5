// The odometer CSV (`--odometer-data`): parsed and validated; samples the reader accepts are
// fitted as Alg. 4.1, as every mission does at start.
#include <sstream>

#include "fuzz/fuzz_support.h"
#include "omniguide/calib/odometer_model.h"

using namespace omniguide;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(fuzz::AsText(data, size));
  const Expected<calib::OdometerSamples> samples = calib::ParseOdometerCsv(in, "fuzz.csv");
  if (!samples) return 0;
  (void)calib::CalibrateOdometer(*samples, calib::OdometerModelOptions{});
  return 0;
}
