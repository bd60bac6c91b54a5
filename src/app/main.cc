// Thin executable: all behaviour lives in omniguide::app::RunCli (and is tested there).
#include <iostream>
#include <string>
#include <vector>

#include "omniguide/app/cli.h"
#ifdef OMNIGUIDE_WITH_ROS
#include "replay.h"
#endif

int main(int argc, char** argv) {
  std::ios::sync_with_stdio(false);
#ifdef OMNIGUIDE_WITH_ROS
  omniguide::ros_adapter::InstallReplay();  // `omniguide replay` (ros/replay.cc)
#endif
  const std::vector<std::string> args(argv, argv + argc);
  return omniguide::app::RunCli(args, std::cin, std::cout, std::cerr);
}
