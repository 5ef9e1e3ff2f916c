#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "dvs/core/sensors/sensor_error.hpp"

namespace dvs::core {

// Field-level parsing shared by every text reader. Every function throws SensorFormatError naming
// `at` and `what` (e.g. "gyro time t in seconds") when the field is not what was expected.

std::string_view trim(std::string_view s);
// A field in quotes for a message, cut at 40 characters, control bytes shown as '?'.
std::string quote_field(std::string_view field);

// Splits on `delim`, trimming blanks around each field. An empty line gives one empty field.
std::vector<std::string_view> split_fields(std::string_view line, char delim);
// Splits on runs of spaces and tabs (no empty fields).
std::vector<std::string_view> split_blanks(std::string_view line);
// Commas if the line has one, otherwise blanks.
std::vector<std::string_view> split_auto(std::string_view line);

// A finite decimal number (NaN and Inf are refused; a leading '+' is allowed).
double parse_finite_double(std::string_view field, const LineRef& at, std::string_view what);
std::int64_t parse_int64(std::string_view field, const LineRef& at, std::string_view what);

// Exact decimal scaling: round(value * 10^pow10) as int64, computed on the decimal digits
// themselves (no binary floating point), rounding half away from zero. Accepts "12", "-1.5",
// "4.328040426741000265e+06". With pow10 = 9 a time in seconds becomes ns exact to 1 ns whatever
// its magnitude. Refuses results outside int64.
std::int64_t parse_decimal_scaled(std::string_view field, int pow10, const LineRef& at,
                                  std::string_view what);

// Scales an already-parsed double (e.g. a tscale product) to ns with llround, refusing overflow.
std::int64_t seconds_to_ns(double seconds, const LineRef& at, std::string_view what);

}  // namespace dvs::core
