// Runs the CLI in-process for the tests: exit code and both streams.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "omniguide/app/cli.h"

namespace omniguide::testing {

struct CliResult {
  int code = -1;
  std::string out, err;
};

/// `omniguide args…` with `input` on stdin.
inline CliResult RunVerb(std::vector<std::string> args, const std::string& input = "") {
  args.insert(args.begin(), "omniguide");
  std::istringstream in(input);
  std::ostringstream out, err;
  CliResult result;
  result.code = app::RunCli(args, in, out, err);
  result.out = out.str();
  result.err = err.str();
  return result;
}

}  // namespace omniguide::testing
