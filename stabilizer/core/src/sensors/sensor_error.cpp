#include "dvs/core/sensors/sensor_error.hpp"

namespace dvs::core {
namespace {

std::string compose(const std::string& file, std::size_t line, const std::string& expected,
                    const std::string& found) {
  std::string msg = file.empty() ? std::string("<input>") : file;
  if (line > 0) {
    msg += ":" + std::to_string(line);
  }
  msg += ": expected " + expected;
  if (!found.empty()) {
    msg += ", found " + found;
  }
  return msg;
}

}  // namespace

SensorFormatError::SensorFormatError(std::string file, std::size_t line, std::string expected,
                                     std::string found)
    : std::runtime_error(compose(file, line, expected, found)),
      file_(std::move(file)),
      line_(line),
      expected_(std::move(expected)),
      found_(std::move(found)) {}

std::string SensorWarning::to_string() const {
  return (file.empty() ? std::string("<input>") : file) +
         (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + message;
}

const std::string& LineRef::file_name() const {
  static const std::string kUnnamed;
  return file != nullptr ? *file : kUnnamed;
}

void throw_format_error(const LineRef& at, std::string expected, std::string found) {
  throw SensorFormatError(at.file_name(), at.line, std::move(expected), std::move(found));
}

}  // namespace dvs::core
