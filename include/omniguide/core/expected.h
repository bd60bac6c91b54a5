// Error values for library code: the library never exits or throws across its API for bad
// input; it returns an Error naming what is wrong, and the CLI maps it to an exit code.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace omniguide {

/// What kind of failure an Error is; the CLI maps kInvalidInput to exit 2, the rest to 1.
enum class ErrorCode {
  kInvalidInput,  ///< a file, flag or value is malformed or out of range
  kIo,            ///< a file could not be read or written
  kRuntime,       ///< a computation failed (no convergence, degenerate geometry)
};

struct Error {
  ErrorCode code = ErrorCode::kRuntime;
  std::string message;  ///< names the file / key / line and the reason

  static Error InvalidInput(std::string message) {
    return {ErrorCode::kInvalidInput, std::move(message)};
  }
  static Error Io(std::string message) { return {ErrorCode::kIo, std::move(message)}; }
  static Error Runtime(std::string message) { return {ErrorCode::kRuntime, std::move(message)}; }
};

/// A value or the Error that prevented it (a small stand-in for C++23 std::expected).
template <typename T>
class Expected {
 public:
  Expected(T value) : storage_(std::move(value)) {}      // NOLINT: implicit by design
  Expected(Error error) : storage_(std::move(error)) {}  // NOLINT: implicit by design

  bool has_value() const { return std::holds_alternative<T>(storage_); }
  explicit operator bool() const { return has_value(); }

  /// Precondition: has_value().
  const T& value() const& { return std::get<T>(storage_); }
  T& value() & { return std::get<T>(storage_); }
  T&& value() && { return std::get<T>(std::move(storage_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  /// Precondition: !has_value().
  const Error& error() const { return std::get<Error>(storage_); }

 private:
  std::variant<T, Error> storage_;
};

/// Success or an Error, for operations without a result value.
class Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}  // NOLINT: implicit by design
  static Status Ok() { return {}; }

  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  /// Precondition: !ok().
  const Error& error() const { return *error_; }

 private:
  std::optional<Error> error_;
};

}  // namespace omniguide

#define OMNIGUIDE_CONCAT_INNER(a, b) a##b
#define OMNIGUIDE_CONCAT(a, b) OMNIGUIDE_CONCAT_INNER(a, b)
/// `OMNIGUIDE_ASSIGN_OR_RETURN(x, Compute());` assigns the value of an Expected to x, or
/// returns its Error from the enclosing function (which must return Expected<…> or Status).
#define OMNIGUIDE_ASSIGN_OR_RETURN(lhs, expr)                       \
  auto OMNIGUIDE_CONCAT(omniguide_expected_, __LINE__) = (expr);    \
  if (!OMNIGUIDE_CONCAT(omniguide_expected_, __LINE__)) {           \
    return OMNIGUIDE_CONCAT(omniguide_expected_, __LINE__).error(); \
  }                                                                 \
  lhs = std::move(*OMNIGUIDE_CONCAT(omniguide_expected_, __LINE__))
