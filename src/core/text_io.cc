#include "omniguide/core/text_io.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

namespace omniguide {
namespace {

std::string_view Trim(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) {
    text.remove_prefix(1);
  }
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) {
    text.remove_suffix(1);
  }
  return text;
}

bool LooksLikeHeader(const std::vector<std::string>& fields) {
  for (const std::string& field : fields) {
    if (!ParseDouble(field).has_value()) return true;
  }
  return false;
}

}  // namespace

std::optional<double> ParseDouble(std::string_view text) {
  text = Trim(text);
  if (text.empty()) return std::nullopt;
  if (text.front() == '+') text.remove_prefix(1);  // from_chars refuses a leading '+'
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

std::optional<double> ParseFiniteDouble(std::string_view text) {
  const std::optional<double> value = ParseDouble(text);
  if (!value || !std::isfinite(*value)) return std::nullopt;
  return value;
}

std::vector<std::string> SplitCsvLine(std::string_view line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::string_view field = line.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    fields.emplace_back(Trim(field));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

Expected<CsvTable> ReadNumericCsv(std::istream& in, std::string_view source,
                                  const CsvReadOptions& options) {
  CsvTable table;
  std::string line;
  std::size_t line_number = 0;
  std::size_t expected_columns = options.columns;
  bool seen_first = false;
  const auto fail = [&](const std::string& reason) {
    return Error::InvalidInput(std::string(source) + ":" + std::to_string(line_number) + ": " +
                               reason);
  };
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string_view trimmed = Trim(line);
    if (trimmed.empty() || trimmed.front() == '#') continue;
    std::vector<std::string> fields = SplitCsvLine(trimmed);
    if (!seen_first) {
      seen_first = true;
      if (options.allow_header && LooksLikeHeader(fields)) {
        table.header = std::move(fields);
        if (expected_columns == 0) expected_columns = table.header.size();
        if (table.header.size() != expected_columns) {
          return fail("header has " + std::to_string(table.header.size()) + " columns, expected " +
                      std::to_string(expected_columns));
        }
        continue;
      }
    }
    if (expected_columns == 0) expected_columns = fields.size();
    if (fields.size() != expected_columns) {
      return fail("expected " + std::to_string(expected_columns) + " comma-separated values, got " +
                  std::to_string(fields.size()));
    }
    std::vector<double> row;
    row.reserve(fields.size());
    for (std::size_t column = 0; column < fields.size(); ++column) {
      const std::optional<double> value = ParseDouble(fields[column]);
      const std::string where = "column " + std::to_string(column + 1);
      if (!value) return fail(where + ": '" + fields[column] + "' is not a number");
      if (!options.allow_non_finite && !std::isfinite(*value)) {
        return fail(where + ": '" + fields[column] + "' is not a finite number");
      }
      row.push_back(*value);
    }
    table.rows.push_back(std::move(row));
    table.line_numbers.push_back(line_number);
  }
  if (in.bad()) return Error::Io(std::string(source) + ": read error");
  return table;
}

namespace {

/// The temporary name a writer uses beside `path`: hidden, and unique per process and call, so
/// two writers (or two threads) never share one. A writer killed mid-write leaves it behind;
/// RemoveStaleTemporaries clears it on the next save of the same file.
std::filesystem::path TemporaryFor(const std::filesystem::path& directory,
                                   const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  return directory / ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                      std::to_string(counter.fetch_add(1)));
}

/// Removes temporaries of `path` left by writers that no longer run (killed mid-write): their
/// pid (the first number after ".tmp-") is gone. A live writer's temporary is left alone.
void RemoveStaleTemporaries(const std::filesystem::path& directory,
                            const std::filesystem::path& path) {
  const std::string prefix = "." + path.filename().string() + ".tmp-";
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(directory, error)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string_view rest = std::string_view(name).substr(prefix.size());
    long pid = 0;
    const auto [end, status] = std::from_chars(rest.data(), rest.data() + rest.size(), pid);
    if (status != std::errc() || end == rest.data() || pid <= 0) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code ignored;
    std::filesystem::remove(entry.path(), ignored);
  }
}

/// write(2) until done, retrying on EINTR and short writes.
bool WriteAll(int fd, std::string_view contents) {
  while (!contents.empty()) {
    const ssize_t written = ::write(fd, contents.data(), contents.size());
    if (written < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    contents.remove_prefix(static_cast<std::size_t>(written));
  }
  return true;
}

}  // namespace

Status WriteFileAtomically(const std::filesystem::path& path, std::string_view contents) {
  const std::filesystem::path directory =
      path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  const std::filesystem::path temporary = TemporaryFor(directory, path);
  // 0666 before the umask, as std::ofstream would create it.
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    return Error::Io(path.string() + ": cannot create '" + temporary.string() +
                     "': " + std::strerror(errno));
  }
  // The data reaches the disk before the rename makes it the file: after a power cut the
  // name holds the old contents or the new, never a new name over blocks not yet written.
  const bool written = WriteAll(fd, contents) && ::fsync(fd) == 0;
  const int write_errno = errno;
  if (::close(fd) != 0 || !written) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    return Error::Io(path.string() +
                     ": write failed: " + std::strerror(written ? errno : write_errno));
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    return Error::Io(path.string() + ": cannot rename temporary file: " + error.message());
  }
  // The rename itself is durable once the directory is: fsync it too.
  const int directory_fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (directory_fd >= 0) {
    const bool synced = ::fsync(directory_fd) == 0;
    ::close(directory_fd);
    if (!synced) return Error::Io(directory.string() + ": fsync failed: " + std::strerror(errno));
  }
  RemoveStaleTemporaries(directory, path);
  return Status::Ok();
}

Expected<std::string> ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error::Io(path.string() + ": cannot open for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Error::Io(path.string() + ": read error");
  return buffer.str();
}

}  // namespace omniguide
