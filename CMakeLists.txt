cmake_minimum_required(VERSION 3.22)
project(omniguide VERSION 0.1.0 LANGUAGES CXX)

# One library (omniguide), thin executables, tests beside the sources (x.cc, x_test.cc),
# benchmarks under bench/. See ../shared/DESIGN.md (architecture) and README.md.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(OMNIGUIDE_BUILD_TESTS "Build the unit tests" ON)
option(OMNIGUIDE_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(OMNIGUIDE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

# Debian's ccache as the compiler launcher when present (scripts/install-deps.sh installs it):
# a clean clone on a machine that has built before reuses its objects. OMNIGUIDE_CCACHE=OFF
# turns it off; an explicit CMAKE_CXX_COMPILER_LAUNCHER wins.
option(OMNIGUIDE_CCACHE "Use ccache as the compiler launcher when it is installed" ON)
if(OMNIGUIDE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(OMNIGUIDE_CCACHE_PROGRAM ccache)
  if(OMNIGUIDE_CCACHE_PROGRAM)
    # base_dir makes paths under the clone relative in the hash and nohashdir leaves the build
    # directory out of it, so two clones in different folders share their objects.
    set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}
        CCACHE_NOHASHDIR=1 ${OMNIGUIDE_CCACHE_PROGRAM})
  endif()
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

add_compile_options(-Wall -Wextra -Werror)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string operator+ at -O3
  # (GCC bug 105329, fixed in 13); the warning stays on for other compilers.
  add_compile_options(-Wno-restrict)
endif()
if(OMNIGUIDE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # Statistical acceptance tests render hundreds of frames; under the sanitizers they run a
  # subset (testing::SampleStride) since their job there is memory and UB safety.
  add_compile_definitions(OMNIGUIDE_SANITIZED=1)
  # Eigen picks its heap allocator by __SANITIZE_ADDRESS__: under ASan its own aligned malloc,
  # otherwise glibc's (16-byte aligned on x86-64, and so is ASan's malloc). Debian's libceres is
  # built without ASan, and Eigen templates instantiated on both sides of the link would then
  # free with one allocator what the other allocated (ASan "bad-free" in Ceres's covariance).
  # Both sides use glibc's.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d ccalib)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Ceres 2 REQUIRED)
find_package(Threads REQUIRED)

# ---- the library -------------------------------------------------------------------------
file(GLOB_RECURSE OMNIGUIDE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cc)
list(FILTER OMNIGUIDE_SOURCES EXCLUDE REGEX "_test\\.cc$")
list(FILTER OMNIGUIDE_SOURCES EXCLUDE REGEX "/src/app/main\\.cc$")
list(FILTER OMNIGUIDE_SOURCES EXCLUDE REGEX "/src/testing/")

add_library(omniguide ${OMNIGUIDE_SOURCES})
target_include_directories(omniguide PUBLIC ${PROJECT_SOURCE_DIR}/include
                           PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(omniguide PUBLIC OMNIGUIDE_VERSION="${PROJECT_VERSION}")
target_link_libraries(omniguide
  PUBLIC Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json CLI11::CLI11 fmt::fmt Threads::Threads
          Ceres::ceres)

# ---- the executable ----------------------------------------------------------------------
add_executable(omniguide_cli src/app/main.cc)
set_target_properties(omniguide_cli PROPERTIES OUTPUT_NAME omniguide)
target_link_libraries(omniguide_cli PRIVATE omniguide)

# ---- tests -------------------------------------------------------------------------------
if(OMNIGUIDE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB_RECURSE OMNIGUIDE_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*_test.cc)
  add_executable(omniguide_tests ${OMNIGUIDE_TESTS} ${PROJECT_SOURCE_DIR}/src/testing/source_dir.cc)
  target_include_directories(omniguide_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(omniguide_tests PRIVATE omniguide GTest::gtest GTest::gtest_main
                        nlohmann_json::nlohmann_json yaml-cpp)
  # The clone's path is compiled into one small file only, so every other test object is the
  # same in any clone (and ccache serves it).
  set_source_files_properties(${PROJECT_SOURCE_DIR}/src/testing/source_dir.cc PROPERTIES
    COMPILE_DEFINITIONS "OMNIGUIDE_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
  add_dependencies(omniguide_tests omniguide_cli)
  gtest_discover_tests(omniguide_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "OMNIGUIDE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  # End-to-end checks of the real executable (exit codes, stdout/stderr), see tests/cli/.
  add_test(NAME cli_end_to_end
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/run.sh $<TARGET_FILE:omniguide_cli>
                   ${PROJECT_SOURCE_DIR})
  if(OMNIGUIDE_SANITIZE)
    # The script leaves out its slowest rendering runs there (the unit tests cover that code).
    set_tests_properties(cli_end_to_end PROPERTIES ENVIRONMENT "OMNIGUIDE_SANITIZED=1")
  endif()
endif()

# ---- the ROS 1 adapter (ros/) ------------------------------------------------------------
# AUTO: built when Debian's ROS 1 development packages are found; ON: required; OFF: never.
set(OMNIGUIDE_ROS AUTO CACHE STRING "Build the ROS 1 adapter (AUTO, ON, OFF)")
set_property(CACHE OMNIGUIDE_ROS PROPERTY STRINGS AUTO ON OFF)
if(NOT OMNIGUIDE_ROS STREQUAL "OFF")
  find_package(PkgConfig)
  if(PkgConfig_FOUND)
    pkg_check_modules(OMNIGUIDE_ROS_DEPS QUIET IMPORTED_TARGET roscpp tf2_ros)
  endif()
  if(OMNIGUIDE_ROS_DEPS_FOUND)
    message(STATUS "omniguide: building the ROS 1 adapter (ros/)")
    add_subdirectory(ros)
  elseif(OMNIGUIDE_ROS STREQUAL "ON")
    message(FATAL_ERROR "OMNIGUIDE_ROS=ON but the ROS 1 development packages were not found "
                        "(scripts/install-deps.sh installs them)")
  else()
    message(STATUS "omniguide: ROS 1 development packages not found; not building ros/")
  endif()
endif()

# ---- benchmarks --------------------------------------------------------------------------
if(OMNIGUIDE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB OMNIGUIDE_BENCHES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*_benchmark.cc)
  foreach(bench_source ${OMNIGUIDE_BENCHES})
    get_filename_component(bench_name ${bench_source} NAME_WE)
    add_executable(${bench_name} ${bench_source})
    target_link_libraries(${bench_name} PRIVATE omniguide benchmark::benchmark)
    target_compile_definitions(${bench_name} PRIVATE OMNIGUIDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
