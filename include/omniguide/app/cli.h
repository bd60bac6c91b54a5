// The `omniguide` command line: one verb per use (docs/design.md "CLI"). Results go to `out`
// (`--json` for a machine-readable object), messages to `err`. Exit 0 on success, 2 on bad
// usage or bad input (the message names what is wrong), 1 on a runtime failure.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace omniguide::app {

/// Runs the CLI on `args` (args[0] is the program name). Never exits the process.
int RunCli(const std::vector<std::string>& args, std::istream& in, std::ostream& out,
           std::ostream& err);

}  // namespace omniguide::app
