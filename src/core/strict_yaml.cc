#include "core/strict_yaml.h"

#include <charconv>
#include <cmath>

#include "omniguide/core/text_io.h"

namespace omniguide::yaml {

Expected<YAML::Node> Parse(const std::string& text, const std::string& source) {
  try {
    YAML::Node node = YAML::Load(text);
    return node;
  } catch (const YAML::Exception& error) {
    return Error::InvalidInput(source + ": line " + std::to_string(error.mark.line + 1) +
                               ": YAML syntax error: " + error.msg);
  }
}

Object::Object(YAML::Node node, std::string source, std::string path)
    : node_(std::move(node)), source_(std::move(source)), path_(std::move(path)) {}

std::string Object::KeyPath(std::string_view key) const {
  if (path_.empty()) return std::string(key);
  if (key.empty()) return path_;
  return path_ + "." + std::string(key);
}

std::string Object::LineOf(const YAML::Node& node) const {
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return "";
  return " (line " + std::to_string(mark.line + 1) + ")";
}

Error Object::Fail(std::string_view key, const std::string& reason) const {
  // Note: never assign one YAML::Node to another here; yaml-cpp's operator= writes through to
  // the node referred to, which would overwrite the document.
  const bool has_child = !key.empty() && node_.IsMap() && node_[std::string(key)];
  const std::string line = has_child ? LineOf(node_[std::string(key)]) : LineOf(node_);
  const std::string where = KeyPath(key);
  return Error::InvalidInput(source_ + ": " + (where.empty() ? "" : where + line + ": ") + reason);
}

Status Object::CheckKeys(std::initializer_list<std::string_view> known) const {
  return CheckKeys(std::vector<std::string_view>(known));
}

Status Object::CheckKeys(const std::vector<std::string_view>& known) const {
  if (!node_.IsMap()) return Fail("", "expected a mapping of keys to values");
  for (const auto& entry : node_) {
    // A key written as a list or a mapping (`[a, b]: 1`, `? {a: 1}`) names nothing: refused
    // here, since converting it to text throws.
    if (!entry.first.IsScalar()) {
      return Error::InvalidInput(source_ + ": " + KeyPath("") + LineOf(entry.first) +
                                 (path_.empty() ? "" : ": ") +
                                 "a key must be a plain name, not a list or a mapping");
    }
    const std::string key = entry.first.Scalar();
    bool found = false;
    for (std::string_view candidate : known) found = found || candidate == key;
    if (!found) {
      std::string list;
      for (std::string_view candidate : known)
        list += (list.empty() ? "" : ", ") + std::string(candidate);
      return Error::InvalidInput(source_ + ": " + KeyPath(key) + LineOf(entry.first) +
                                 ": unknown key (expected one of: " + list + ")");
    }
  }
  return Status::Ok();
}

bool Object::Has(std::string_view key) const {
  return node_.IsMap() && static_cast<bool>(node_[std::string(key)]);
}

std::size_t Object::SequenceSize(std::string_view key) const {
  if (!Has(key)) return 0;
  const YAML::Node value = node_[std::string(key)];
  return value.IsSequence() ? value.size() : 0;
}

Expected<std::optional<double>> Object::OptionalNumber(std::string_view key) const {
  if (!Has(key)) return std::optional<double>();
  const YAML::Node value = node_[std::string(key)];
  if (!value.IsScalar()) return Fail(key, "expected a number");
  const std::string text = value.Scalar();
  const std::optional<double> parsed = ParseDouble(text);
  if (!parsed) return Fail(key, "'" + text + "' is not a number");
  if (!std::isfinite(*parsed)) return Fail(key, "'" + text + "' is not a finite number");
  return std::optional<double>(*parsed);
}

Expected<double> Object::Number(std::string_view key) const {
  if (!Has(key)) return Fail(key, "missing required key");
  Expected<std::optional<double>> value = OptionalNumber(key);
  if (!value) return value.error();
  return **value;
}

Expected<int> Object::Integer(std::string_view key) const {
  if (!Has(key)) return Fail(key, "missing required key");
  const YAML::Node value = node_[std::string(key)];
  if (!value.IsScalar()) return Fail(key, "expected an integer");
  const std::string text = value.Scalar();
  int parsed = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), parsed);
  if (error != std::errc() || end != text.data() + text.size()) {
    return Fail(key, "'" + text + "' is not an integer");
  }
  return parsed;
}

Expected<std::vector<double>> Object::Numbers(std::string_view key, std::size_t size) const {
  if (!Has(key)) return Fail(key, "missing required key");
  const YAML::Node value = node_[std::string(key)];
  if (!value.IsSequence() || value.size() != size) {
    return Fail(key, "expected a list of " + std::to_string(size) + " numbers");
  }
  std::vector<double> numbers;
  for (std::size_t i = 0; i < size; ++i) {
    const YAML::Node item = value[i];
    const std::string text = item.IsScalar() ? item.Scalar() : std::string("<not a scalar>");
    const std::optional<double> parsed = ParseDouble(text);
    if (!parsed || !std::isfinite(*parsed)) {
      return Fail(key,
                  "element " + std::to_string(i + 1) + " '" + text + "' is not a finite number");
    }
    numbers.push_back(*parsed);
  }
  return numbers;
}

namespace {

std::optional<double> FiniteScalar(const YAML::Node& item) {
  if (!item.IsScalar()) return std::nullopt;
  const std::optional<double> parsed = ParseDouble(item.Scalar());
  if (!parsed || !std::isfinite(*parsed)) return std::nullopt;
  return parsed;
}

}  // namespace

Expected<std::vector<double>> Object::NumberList(std::string_view key) const {
  if (!Has(key)) return Fail(key, "missing required key");
  const YAML::Node value = node_[std::string(key)];
  if (!value.IsSequence()) return Fail(key, "expected a list of numbers");
  std::vector<double> numbers;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::optional<double> parsed = FiniteScalar(value[i]);
    if (!parsed) return Fail(key, "element " + std::to_string(i + 1) + " is not a finite number");
    numbers.push_back(*parsed);
  }
  return numbers;
}

Expected<std::vector<std::vector<double>>> Object::NumberRows(std::string_view key,
                                                              std::size_t columns) const {
  if (!Has(key)) return Fail(key, "missing required key");
  const YAML::Node value = node_[std::string(key)];
  if (!value.IsSequence())
    return Fail(key, "expected a list of [" + std::to_string(columns) + " numbers]");
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const YAML::Node row = value[i];
    const std::string where = "entry " + std::to_string(i + 1) + LineOf(row) + ": ";
    if (!row.IsSequence() || row.size() != columns) {
      return Fail(key, where + "expected a list of " + std::to_string(columns) + " numbers");
    }
    std::vector<double> numbers;
    for (std::size_t j = 0; j < columns; ++j) {
      const std::optional<double> parsed = FiniteScalar(row[j]);
      if (!parsed) {
        return Fail(key, where + "element " + std::to_string(j + 1) + " '" +
                             (row[j].IsScalar() ? row[j].Scalar() : std::string("?")) +
                             "' is not a finite number");
      }
      numbers.push_back(*parsed);
    }
    rows.push_back(std::move(numbers));
  }
  return rows;
}

Expected<std::vector<Object>> Object::Children(std::string_view key) const {
  if (!Has(key)) return Fail(key, "missing required key");
  const YAML::Node value = node_[std::string(key)];
  if (!value.IsSequence()) return Fail(key, "expected a list");
  std::vector<Object> children;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string path = KeyPath(key) + "[" + std::to_string(i) + "]";
    if (!value[i].IsMap()) {
      return Error::InvalidInput(source_ + ": " + path + LineOf(value[i]) + ": expected a mapping");
    }
    children.emplace_back(value[i], source_, path);
  }
  return children;
}

Expected<std::string> Object::String(std::string_view key) const {
  if (!Has(key)) return Fail(key, "missing required key");
  const YAML::Node value = node_[std::string(key)];
  if (!value.IsScalar()) return Fail(key, "expected a string");
  return value.Scalar();
}

Expected<Object> Object::Child(std::string_view key) const {
  if (!Has(key)) return Fail(key, "missing required key");
  const YAML::Node value = node_[std::string(key)];
  if (!value.IsMap()) return Fail(key, "expected a mapping");
  return Object(value, source_, KeyPath(key));
}

}  // namespace omniguide::yaml
