// The third-party headers most of the library's sources include, precompiled once per build
// (CMakeLists.txt, OMNIGUIDE_PCH; Clang only). Only headers outside omniguide belong here, so
// the layering between the modules stays as each source's own includes say. Every source still
// includes what it uses: a GCC build has no precompiled header.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
