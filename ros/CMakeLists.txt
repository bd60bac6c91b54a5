# The ROS 1 adapter (docs/design.md: outside the core library, which never includes a ROS
# header): omniguide_ros (the missions on ROS topics), omniguide_sim_ros (the simulator as a
# ROS robot), their unit tests and the integration test through a real master. Built when
# Debian's ROS 1 development packages are found (scripts/install-deps.sh installs them).
#
# ROS 1's message headers need C++17 (std::allocator<void>::rebind is gone in C++20), so what
# includes them is a C++17 library (omniguide_ros_io) behind headers without ROS in them
# (robot_handle.h, node_io.h); the two mains are C++20 and use the missions.

# rosbag_storage's pkg-config file needs a pluginlib.pc that Debian 12 does not ship, and its
# bag.h includes pluginlib, whose Debian package is ROS 2's (headers one level down, needing
# class_loader, rcpputils, rcutils and ament_index_cpp): found here by hand.
find_library(OMNIGUIDE_ROSBAG_STORAGE rosbag_storage REQUIRED)
find_library(OMNIGUIDE_ROSLZ4 roslz4 REQUIRED)
set(OMNIGUIDE_ROSBAG_INCLUDES /usr/include/pluginlib /usr/include/class_loader
    /usr/include/rcpputils /usr/include/rcutils /usr/include/ament_index_cpp)
add_library(omniguide_ros_io STATIC conversions.cc ros_robot.cc node_io.cc bag_io.cc)
if(OMNIGUIDE_LIBFUZZER)
  # The message decoding is a reader too (fuzz_ros_messages below).
  set_source_files_properties(conversions.cc PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
endif()
set_target_properties(omniguide_ros_io PROPERTIES CXX_STANDARD 17)
target_include_directories(omniguide_ros_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(omniguide_ros_io SYSTEM PRIVATE ${OMNIGUIDE_ROSBAG_INCLUDES})
target_link_libraries(omniguide_ros_io PUBLIC omniguide
                      PRIVATE PkgConfig::OMNIGUIDE_ROS_DEPS nlohmann_json::nlohmann_json
                              ${OMNIGUIDE_ROSBAG_STORAGE} ${OMNIGUIDE_ROSLZ4})

# `omniguide replay` (C++20: it runs the missions), linked into the CLI.
add_library(omniguide_ros_replay STATIC replay.cc)
target_include_directories(omniguide_ros_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(omniguide_ros_replay PRIVATE omniguide_ros_io nlohmann_json::nlohmann_json
                      fmt::fmt)
target_link_libraries(omniguide_cli PRIVATE omniguide_ros_replay)
target_compile_definitions(omniguide_cli PRIVATE OMNIGUIDE_WITH_ROS=1)

foreach(node omniguide_ros omniguide_sim_ros)
  if(node STREQUAL "omniguide_ros")
    add_executable(${node} node_main.cc)
  else()
    add_executable(${node} sim_main.cc)
  endif()
  target_link_libraries(${node} PRIVATE omniguide_ros_io nlohmann_json::nlohmann_json fmt::fmt)
endforeach()

if(OMNIGUIDE_BUILD_TESTS)
  add_executable(omniguide_ros_tests conversions_test.cc)
  set_target_properties(omniguide_ros_tests PROPERTIES CXX_STANDARD 17)
  target_link_libraries(omniguide_ros_tests PRIVATE omniguide_ros_io PkgConfig::OMNIGUIDE_ROS_DEPS
                        GTest::gtest GTest::gtest_main)
  gtest_discover_tests(omniguide_ros_tests DISCOVERY_TIMEOUT 60)
  # NodeIo through a master of its own (rosmaster on a free loopback port, started by main).
  add_executable(omniguide_ros_node_io_tests node_io_test.cc)
  set_target_properties(omniguide_ros_node_io_tests PROPERTIES CXX_STANDARD 17)
  target_link_libraries(omniguide_ros_node_io_tests PRIVATE omniguide_ros_io GTest::gtest)
  gtest_discover_tests(omniguide_ros_node_io_tests DISCOVERY_TIMEOUT 60)
  # The node's message decoding, fuzzed (no seeds: the harness builds messages from any bytes).
  omniguide_add_fuzzer(ros_messages messages_fuzzer.cc)
  set_target_properties(fuzz_ros_messages PROPERTIES CXX_STANDARD 17)
  target_link_libraries(fuzz_ros_messages PRIVATE omniguide_ros_io PkgConfig::OMNIGUIDE_ROS_DEPS)
  # Teach and guide straight_short through a ROS master on the loopback interface. Release
  # builds only: under the sanitizers the ROS libraries are not instrumented, and the unit
  # tests above cover the adapter's conversions there.
  if(NOT OMNIGUIDE_SANITIZE)
    add_test(NAME ros_integration
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/integration.sh
                     $<TARGET_FILE:omniguide_ros> $<TARGET_FILE:omniguide_sim_ros>
                     $<TARGET_FILE:omniguide_cli> ${PROJECT_SOURCE_DIR})
    # Not serial: in lockstep the load of the tests beside it changes nothing it checks. Its
    # COST starts it first (a fresh build has no timings for ctest to order by), so the
    # rest run beside it instead of after it.
    set_tests_properties(ros_integration PROPERTIES TIMEOUT 900 COST 1000)
  endif()
endif()
