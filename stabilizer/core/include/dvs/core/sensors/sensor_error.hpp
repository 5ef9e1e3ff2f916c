#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace dvs::core {

// A malformed sensor log. line() is 1-based; 0 means the file as a whole (missing, empty, too big).
class SensorFormatError : public std::runtime_error {
 public:
  SensorFormatError(std::string file, std::size_t line, std::string expected, std::string found);
  const std::string& file() const { return file_; }
  std::size_t line() const { return line_; }
  const std::string& expected() const { return expected_; }
  const std::string& found() const { return found_; }

 private:
  std::string file_;
  std::size_t line_;
  std::string expected_;
  std::string found_;
};

// A documented repair a reader made (e.g. an exact duplicate sample dropped).
struct SensorWarning {
  std::string file;
  std::size_t line = 0;
  std::string message;
  std::string to_string() const;  // "file:line: message"
};
using SensorWarnings = std::vector<SensorWarning>;

// Where a field came from, for messages.
struct LineRef {
  const std::string* file = nullptr;
  std::size_t line = 0;
  const std::string& file_name() const;
};

[[noreturn]] void throw_format_error(const LineRef& at, std::string expected, std::string found);

}  // namespace dvs::core
