// Internal helper for the strict YAML readers (camera.yaml, and later world.yaml): every
// field is validated, unknown keys are refused, and every message names the file, the key
// path and the line. Not a public header: yaml-cpp stays an implementation detail.
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "omniguide/core/expected.h"

namespace omniguide::yaml {

/// Parses YAML text; the error names `source` and the line of the syntax error.
Expected<YAML::Node> Parse(const std::string& text, const std::string& source);

/// A YAML mapping at a key path ("" for the document root, "mirror1", "mount" …).
class Object {
 public:
  Object(YAML::Node node, std::string source, std::string path);

  /// Fails unless the node is a mapping whose keys are all in `known`.
  Status CheckKeys(std::initializer_list<std::string_view> known) const;
  Status CheckKeys(const std::vector<std::string_view>& known) const;
  bool Has(std::string_view key) const;
  /// Length of the sequence at `key` (0 when absent or not a sequence).
  std::size_t SequenceSize(std::string_view key) const;

  /// A required finite number; optional ones return nullopt when absent.
  Expected<double> Number(std::string_view key) const;
  Expected<std::optional<double>> OptionalNumber(std::string_view key) const;
  Expected<int> Integer(std::string_view key) const;
  /// A sequence of exactly `size` finite numbers.
  Expected<std::vector<double>> Numbers(std::string_view key, std::size_t size) const;
  /// A sequence of any length of finite numbers.
  Expected<std::vector<double>> NumberList(std::string_view key) const;
  /// A sequence of rows, each a sequence of exactly `columns` finite numbers.
  Expected<std::vector<std::vector<double>>> NumberRows(std::string_view key,
                                                        std::size_t columns) const;
  /// A sequence of mappings.
  Expected<std::vector<Object>> Children(std::string_view key) const;
  Expected<std::string> String(std::string_view key) const;
  Expected<Object> Child(std::string_view key) const;

  /// "file: path.key (line N): reason".
  Error Fail(std::string_view key, const std::string& reason) const;
  const std::string& source() const { return source_; }

 private:
  std::string KeyPath(std::string_view key) const;
  std::string LineOf(const YAML::Node& node) const;

  YAML::Node node_;
  std::string source_;
  std::string path_;
};

}  // namespace omniguide::yaml
