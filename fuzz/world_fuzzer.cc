// world.yaml: parsed and validated; a world the reader accepts must then make a simulator,
// step, scan and render without faulting, since the simulator trusts what the reader passed.
#include "fuzz/fuzz_support.h"
#include "omniguide/sim/simulator.h"
#include "omniguide/sim/world.h"

using namespace omniguide;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Expected<sim::World> world = sim::ParseWorldYaml(fuzz::AsText(data, size), "fuzz.yaml");
  if (!world) return 0;
  // 100 × 75 px: the scene's geometry is what is under test, not the picture.
  Expected<std::unique_ptr<sim::Simulator>> simulator =
      sim::Simulator::Create(*world, fuzz::ShippedCamera(16));
  if (!simulator) return 0;
  sim::Simulator& sim = **simulator;
  for (int i = 0; i < 3; ++i) sim.Step();
  (void)sim.SonarAt(Pose2{0.5, 0.1, 0.2}, 1.0);
  (void)sim.RenderAt(Pose2{0.0, 0.0, 0.0}, 0.5, sim::RenderOptions{});
  return 0;
}
