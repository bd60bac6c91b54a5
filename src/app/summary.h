// The summary every mission verb ends with (`learn`, `guide`): one JSON object, written to
// --summary-out when named, printed as JSON with --json, else as text on stdout with the
// mission's log on stderr.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "omniguide/core/expected.h"

namespace omniguide::app {

using Json = nlohmann::ordered_json;

struct SummaryOutput {
  std::string file;   ///< also write the JSON here, through a temporary file (empty: no)
  bool json = false;  ///< stdout gets the JSON instead of the text
};

/// `text` and `log` are what a person reads when `where.json` is off.
Status EmitSummary(const Json& summary, const SummaryOutput& where, const std::string& text,
                   const std::vector<std::string>& log, std::ostream& out, std::ostream& err);

/// A finite number, or null (JSON has no ∞ or NaN).
inline Json FiniteOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

}  // namespace omniguide::app
