// Small, strict text I/O shared by the readers and the CLI: number parsing, numeric CSV with
// line numbers in every message, and crash-safe file writes (temporary file + rename).
#pragma once

#include <cstddef>
#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "omniguide/core/expected.h"

namespace omniguide {

/// Parses a whole string as a finite or non-finite double ("nan", "inf" accepted; the caller
/// decides whether they are allowed). Leading/trailing blanks are ignored; anything else fails.
std::optional<double> ParseDouble(std::string_view text);

/// Parses a finite double; non-finite values fail.
std::optional<double> ParseFiniteDouble(std::string_view text);

/// One numeric CSV table. `line_numbers[i]` is the 1-based input line of `rows[i]`.
struct CsvTable {
  std::vector<std::string> header;  ///< empty when the input had no header line
  std::vector<std::vector<double>> rows;
  std::vector<std::size_t> line_numbers;
};

struct CsvReadOptions {
  /// Number of columns every data row must have; 0 accepts any count ≥ 1 (but the same on
  /// every row).
  std::size_t columns = 0;
  /// Accept one header line (the first non-comment line, if it is not numeric).
  bool allow_header = true;
  /// Accept "nan"/"inf" values; otherwise they are refused with their line number.
  bool allow_non_finite = false;
};

/// Reads comma-separated numbers. Blank lines and lines starting with '#' are skipped.
/// Errors name `source` (a file name or "stdin"), the line number and the reason.
Expected<CsvTable> ReadNumericCsv(std::istream& in, std::string_view source,
                                  const CsvReadOptions& options);

/// Splits on commas and trims blanks around each field.
std::vector<std::string> SplitCsvLine(std::string_view line);

/// Writes `contents` to `path` through a temporary file in the same directory and renames it
/// over the target, so a crash never leaves a half-written file.
Status WriteFileAtomically(const std::filesystem::path& path, std::string_view contents);

/// Reads a whole file; the error names the path.
Expected<std::string> ReadFile(const std::filesystem::path& path);

}  // namespace omniguide
