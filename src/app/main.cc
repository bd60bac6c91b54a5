// Thin executable: all behaviour lives in omniguide::app::RunCli (and is tested there).
#include <iostream>
#include <string>
#include <vector>

#include "omniguide/app/cli.h"

int main(int argc, char** argv) {
  std::ios::sync_with_stdio(false);
  const std::vector<std::string> args(argv, argv + argc);
  return omniguide::app::RunCli(args, std::cin, std::cout, std::cerr);
}
