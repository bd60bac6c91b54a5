cmake_minimum_required(VERSION 3.22)
project(omniguide VERSION 0.1.0 LANGUAGES CXX)

# One library (omniguide: a static library per module, layered), thin executables, tests
# beside the sources (x.cc, x_test.cc), benchmarks under bench/. See docs/design.md.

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
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    # Relative to the build directory, where Ninja runs every command: an absolute path would
    # differ per clone and keep ccache from sharing objects between them.
    set(ubsan_ignore ${PROJECT_SOURCE_DIR}/cmake/ubsan_ignore.txt)
    if(CMAKE_GENERATOR MATCHES "Ninja")
      file(RELATIVE_PATH ubsan_ignore ${CMAKE_BINARY_DIR} ${ubsan_ignore})
    endif()
    add_compile_options(-fsanitize-ignorelist=${ubsan_ignore})
    # Line tables are all a sanitizer's report needs (function, file and line per frame); full
    # debug info costs an eighth more compile time in this build, which CI builds cold.
    add_compile_options(-gline-tables-only)
  endif()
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

# ---- the library: one target per module ---------------------------------------------------
# Each module is a static library that links only the modules below it, in this order (the
# layering docs/design.md describes):
#   core → fit → robot → optics → calib, sim, vision → nav → mission → report → app
# Its compiler sees only its own headers and those of the modules it links: every module gets
# include roots of its own (symbolic links in the build tree to include/omniguide/<module>, and
# to src/<module> for its private headers; core's private helpers, src/core, are the whole
# library's). An include of a higher module from a lower one is then a missing file, not a
# convention. `omniguide` is all of them, for the executables, tests, benchmarks and fuzzers.
set(OMNIGUIDE_PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json CLI11::CLI11 fmt::fmt
    Threads::Threads Ceres::ceres)
set(OMNIGUIDE_MODULE_INCLUDE ${PROJECT_BINARY_DIR}/module_include)
# omniguide_module(NAME [DEPENDS ...]): the target omniguide_NAME from src/NAME/*.cc.
function(omniguide_module name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "DEPENDS")
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cc)
  list(FILTER sources EXCLUDE REGEX "_test\\.cc$")
  list(FILTER sources EXCLUDE REGEX "/src/app/main\\.cc$")
  set(public ${OMNIGUIDE_MODULE_INCLUDE}/${name}/public)
  set(private ${OMNIGUIDE_MODULE_INCLUDE}/${name}/private)
  file(MAKE_DIRECTORY ${public}/omniguide ${private})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/omniguide/${name} ${public}/omniguide/${name}
       SYMBOLIC)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src/${name} ${private}/${name} SYMBOLIC)
  if(NOT name STREQUAL "core")
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src/core ${private}/core SYMBOLIC)
  endif()
  add_library(omniguide_${name} STATIC ${sources})
  target_include_directories(omniguide_${name} PUBLIC ${public} PRIVATE ${private})
  target_compile_definitions(omniguide_${name} PUBLIC OMNIGUIDE_VERSION="${PROJECT_VERSION}")
  set(deps)
  foreach(dep ${arg_DEPENDS})
    list(APPEND deps omniguide_${dep})
  endforeach()
  target_link_libraries(omniguide_${name} PUBLIC Eigen3::Eigen ${OpenCV_LIBS} ${deps}
                        PRIVATE ${OMNIGUIDE_PRIVATE_DEPS})
  # The modules it may see: itself and everything below it.
  set(sees ${name})
  foreach(dep ${arg_DEPENDS})
    list(APPEND sees ${OMNIGUIDE_SEES_${dep}})
  endforeach()
  list(REMOVE_DUPLICATES sees)
  set(OMNIGUIDE_SEES_${name} ${sees} PARENT_SCOPE)
  set(OMNIGUIDE_MODULES ${OMNIGUIDE_MODULES} ${name} PARENT_SCOPE)
endfunction()
omniguide_module(core)
omniguide_module(fit DEPENDS core)
omniguide_module(robot DEPENDS core)
omniguide_module(optics DEPENDS core fit robot)
omniguide_module(calib DEPENDS core fit optics)
omniguide_module(sim DEPENDS core fit optics robot)
# The ray tracer: square roots without errno (nothing reads it), so they compile to one
# instruction instead of a guarded call. Results are the same.
set_source_files_properties(src/sim/renderer.cc src/sim/scene.cc PROPERTIES
                            COMPILE_OPTIONS "-fno-math-errno")
omniguide_module(vision DEPENDS core fit optics)
omniguide_module(nav DEPENDS core robot)
omniguide_module(mission DEPENDS core calib nav optics robot vision)
omniguide_module(report DEPENDS core nav optics vision)
omniguide_module(app DEPENDS core fit optics robot calib sim vision nav mission report)
add_library(omniguide INTERFACE)
target_link_libraries(omniguide INTERFACE omniguide_app)

# The layering, built: for each module a probe compiled with exactly the include roots its
# sources get, which fails (#error) if it sees a header of a module that is not below it, or
# misses one that is.
foreach(module ${OMNIGUIDE_MODULES})
  set(probe "// Generated: the headers omniguide_${module} may and may not see.\n")
  foreach(other ${OMNIGUIDE_MODULES})
    file(GLOB headers RELATIVE ${PROJECT_SOURCE_DIR}/include
         ${PROJECT_SOURCE_DIR}/include/omniguide/${other}/*.h)
    list(SORT headers)
    list(GET headers 0 header)
    if(other IN_LIST OMNIGUIDE_SEES_${module})
      string(APPEND probe "#if !__has_include(\"${header}\")\n"
             "#error \"omniguide_${module} cannot see ${other}, a module below it\"\n#endif\n")
    else()
      string(APPEND probe "#if __has_include(\"${header}\")\n"
             "#error \"omniguide_${module} sees ${other}, a module not below it\"\n#endif\n")
    endif()
  endforeach()
  file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/layering/${module}_probe.cc CONTENT "${probe}")
  add_library(omniguide_layering_${module} OBJECT ${PROJECT_BINARY_DIR}/layering/${module}_probe.cc)
  target_link_libraries(omniguide_layering_${module} PRIVATE omniguide_${module})
endforeach()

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
  # The long scripts start first (COST: a fresh build has no timings for ctest to order by,
  # and one started last runs alone).
  set_tests_properties(cli_end_to_end PROPERTIES COST 500)
  if(OMNIGUIDE_SANITIZE)
    # The script leaves out its slowest rendering runs there (the unit tests cover that code).
    set_tests_properties(cli_end_to_end PROPERTIES ENVIRONMENT "OMNIGUIDE_SANITIZED=1")
  endif()
  # The demo's report.html in headless Chromium (tests/report/page_test.sh). Optimised builds
  # only: under the sanitizers a demo run takes minutes, and html_report_test.cc covers the
  # page's code there.
  if(NOT OMNIGUIDE_SANITIZE)
    add_test(NAME report_page
             COMMAND bash ${PROJECT_SOURCE_DIR}/tests/report/page_test.sh
                     $<TARGET_FILE:omniguide_cli> ${PROJECT_SOURCE_DIR}
                     ${CMAKE_CURRENT_BINARY_DIR}/report_page)
    set_tests_properties(report_page PROPERTIES TIMEOUT 600 COST 500)
  endif()
endif()

# ---- fuzz harnesses (fuzz/) ---------------------------------------------------------------
# One libFuzzer harness per reader. Built with Clang under the sanitizers (the asan preset), they
# are libFuzzer executables and the suite fuzzes each for OMNIGUIDE_FUZZ_SECONDS from its seeds;
# elsewhere they link fuzz/replay_main.cc and the suite replays the seeds and regression inputs
# once, so an input that once crashed fails every build. Only the readers carry the coverage
# instrumentation libFuzzer steers by: the rest of the library runs at full sanitizer speed in
# the unit tests that share it.
set(OMNIGUIDE_FUZZ_SECONDS 15 CACHE STRING "Seconds the test suite fuzzes each harness")
set(OMNIGUIDE_LIBFUZZER OFF)
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang" AND OMNIGUIDE_SANITIZE)
  set(OMNIGUIDE_LIBFUZZER ON)
  set(OMNIGUIDE_READER_SOURCES src/core/strict_yaml.cc src/core/text_io.cc src/sim/world_io.cc
      src/optics/camera_io.cc src/calib/calibration_io.cc src/nav/path_map.cc
      src/calib/odometer_model.cc)
  set_source_files_properties(${OMNIGUIDE_READER_SOURCES} PROPERTIES COMPILE_OPTIONS
                              -fsanitize=fuzzer-no-link)
endif()
if(OMNIGUIDE_BUILD_TESTS)
  add_library(omniguide_fuzz_support STATIC fuzz/fuzz_support.cc)
  target_include_directories(omniguide_fuzz_support PUBLIC ${PROJECT_SOURCE_DIR}
                             PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(omniguide_fuzz_support PUBLIC omniguide)
  target_compile_definitions(omniguide_fuzz_support PRIVATE
                             OMNIGUIDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(NOT OMNIGUIDE_LIBFUZZER)
    add_library(omniguide_fuzz_replay STATIC fuzz/replay_main.cc)
    target_include_directories(omniguide_fuzz_replay PRIVATE ${PROJECT_SOURCE_DIR})
  endif()
  # omniguide_add_fuzzer(NAME SOURCE SEED_DIR...): the harness fuzz_NAME and its test.
  function(omniguide_add_fuzzer name source)
    add_executable(fuzz_${name} ${source})
    target_link_libraries(fuzz_${name} PRIVATE omniguide_fuzz_support)
    if(OMNIGUIDE_LIBFUZZER)
      target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
      target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    else()
      target_link_libraries(fuzz_${name} PRIVATE omniguide_fuzz_replay)
    endif()
    set(seeds)
    foreach(dir ${ARGN})
      list(APPEND seeds ${PROJECT_SOURCE_DIR}/${dir})
    endforeach()
    add_test(NAME fuzz_${name}
             COMMAND bash ${PROJECT_SOURCE_DIR}/fuzz/run.sh $<TARGET_FILE:fuzz_${name}>
                     $<BOOL:${OMNIGUIDE_LIBFUZZER}> ${OMNIGUIDE_FUZZ_SECONDS}
                     ${CMAKE_CURRENT_BINARY_DIR}/fuzz/${name} ${seeds}
                     ${PROJECT_SOURCE_DIR}/fuzz/regressions/${name})
    set_tests_properties(fuzz_${name} PROPERTIES TIMEOUT 600)
  endfunction()
  omniguide_add_fuzzer(world fuzz/world_fuzzer.cc config/worlds)
  omniguide_add_fuzzer(camera fuzz/camera_fuzzer.cc config)
  omniguide_add_fuzzer(calibration fuzz/calibration_fuzzer.cc fuzz/seeds/calibration)
  omniguide_add_fuzzer(map fuzz/map_fuzzer.cc fuzz/seeds/map)
  omniguide_add_fuzzer(odometer fuzz/odometer_fuzzer.cc data/thesis)
  omniguide_add_fuzzer(image fuzz/image_fuzzer.cc fuzz/seeds/image)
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
