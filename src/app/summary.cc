#include "app/summary.h"

#include "omniguide/core/text_io.h"

namespace omniguide::app {

Status EmitSummary(const Json& summary, const SummaryOutput& where, const std::string& text,
                   const std::vector<std::string>& log, std::ostream& out, std::ostream& err) {
  if (!where.file.empty()) {
    if (Status s = WriteFileAtomically(where.file, summary.dump(2) + "\n"); !s) return s;
  }
  if (where.json) {
    out << summary.dump(2) << "\n";
    return Status::Ok();
  }
  out << text;
  for (const std::string& line : log) err << "  " << line << "\n";
  return Status::Ok();
}

}  // namespace omniguide::app
