// What the libFuzzer harnesses share. Each harness feeds the bytes to the same
// reader the CLI uses and, when the reader accepts them, to the code that uses what it read:
// a reader that lets a bad value through is a crash further on, not at the reader.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "omniguide/optics/two_mirror_camera.h"

namespace omniguide::fuzz {

inline std::string AsText(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// The clone's root (compiled in), for the shipped files a harness needs besides its input.
std::string SourceDir();

/// The shipped camera (config/thesis_camera.yaml) on a sensor `scale_down` times smaller in
/// each direction: the same optics, cheaper frames, so a harness runs many inputs a second.
const optics::TwoMirrorCamera& ShippedCamera(int scale_down);

}  // namespace omniguide::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
