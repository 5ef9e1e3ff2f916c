#include "dvs/core/sensors/text_fields.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <string>

namespace dvs::core {
namespace {}  // namespace

std::string quote_field(std::string_view field) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  for (char c : field.substr(0, kMax)) {
    out +=
        (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) ? '?' : c;
  }
  if (field.size() > kMax) {
    out += "...";
  }
  return out + "'";
}

namespace {

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

}  // namespace

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) {
    s.remove_prefix(1);
  }
  while (!s.empty() && is_blank(s.back())) {
    s.remove_suffix(1);
  }
  return s;
}

std::vector<std::string_view> split_fields(std::string_view line, char delim) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t pos = line.find(delim, start);
    if (pos == std::string_view::npos) {
      out.push_back(trim(line.substr(start)));
      return out;
    }
    out.push_back(trim(line.substr(start, pos - start)));
    start = pos + 1;
  }
}

std::vector<std::string_view> split_blanks(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) {
      ++i;
    }
    const std::size_t start = i;
    while (i < line.size() && !is_blank(line[i])) {
      ++i;
    }
    if (i > start) {
      out.push_back(line.substr(start, i - start));
    }
  }
  return out;
}

std::vector<std::string_view> split_auto(std::string_view line) {
  return line.find(',') != std::string_view::npos ? split_fields(line, ',') : split_blanks(line);
}

double parse_finite_double(std::string_view field, const LineRef& at, std::string_view what) {
  std::string_view f = trim(field);
  if (!f.empty() && f.front() == '+') {
    f.remove_prefix(1);
  }
  double value = 0.0;
  const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), value);
  if (f.empty() || ec != std::errc() || end != f.data() + f.size()) {
    throw_format_error(at, std::string(what) + " (a decimal number)", quote_field(field));
  }
  if (!std::isfinite(value)) {
    throw_format_error(at, std::string(what) + " (a finite number)", quote_field(field));
  }
  return value;
}

std::int64_t parse_int64(std::string_view field, const LineRef& at, std::string_view what) {
  std::string_view f = trim(field);
  if (!f.empty() && f.front() == '+') {
    f.remove_prefix(1);
  }
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), value);
  if (f.empty() || ec != std::errc() || end != f.data() + f.size()) {
    throw_format_error(at, std::string(what) + " (an integer within int64)", quote_field(field));
  }
  return value;
}

std::int64_t parse_decimal_scaled(std::string_view field, int pow10, const LineRef& at,
                                  std::string_view what) {
  const std::string_view f = trim(field);
  const auto fail = [&](const char* kind) {
    throw_format_error(at, std::string(what) + " (" + kind + ")", quote_field(field));
  };
  std::size_t i = 0;
  bool negative = false;
  if (i < f.size() && (f[i] == '+' || f[i] == '-')) {
    negative = f[i] == '-';
    ++i;
  }
  // The significant digits and the power of ten of the last one.
  std::string digits;
  long long exp10 = pow10;
  bool any_digit = false;
  bool seen_point = false;
  for (; i < f.size(); ++i) {
    const char c = f[i];
    if (c >= '0' && c <= '9') {
      any_digit = true;
      if (!(digits.empty() && c == '0')) {
        digits += c;
      }
      if (seen_point) {
        --exp10;
      }
      if (digits.size() > 4096) {
        fail("a decimal number of at most 4096 digits");
      }
    } else if (c == '.' && !seen_point) {
      seen_point = true;
    } else {
      break;
    }
  }
  if (!any_digit) {
    fail("a decimal number");
  }
  if (i < f.size() && (f[i] == 'e' || f[i] == 'E')) {
    ++i;
    bool exp_negative = false;
    if (i < f.size() && (f[i] == '+' || f[i] == '-')) {
      exp_negative = f[i] == '-';
      ++i;
    }
    long long e = 0;
    bool any_exp = false;
    for (; i < f.size() && f[i] >= '0' && f[i] <= '9'; ++i) {
      any_exp = true;
      e = std::min<long long>(e * 10 + (f[i] - '0'), 100000);
    }
    if (!any_exp) {
      fail("a decimal number with digits after its exponent mark");
    }
    exp10 += exp_negative ? -e : e;
  }
  if (i != f.size()) {
    fail("a decimal number");
  }
  if (digits.empty()) {
    return 0;
  }
  // value = digits * 10^exp10; keep the integer part, round on the first dropped digit.
  const long long n = static_cast<long long>(digits.size());
  const long long keep = n + std::min<long long>(exp10, 0);  // digits before the point
  constexpr std::uint64_t kMax =
      static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  std::uint64_t v = 0;
  const auto push = [&](unsigned d) {
    if (v > (kMax - d) / 10) {
      fail("a value that fits int64 nanoseconds");
    }
    v = v * 10 + d;
  };
  for (long long k = 0; k < keep; ++k) {
    push(static_cast<unsigned>(digits[static_cast<std::size_t>(k)] - '0'));
  }
  if (exp10 > 0) {
    if (exp10 > 19) {
      fail("a value that fits int64 nanoseconds");
    }
    for (long long k = 0; k < exp10; ++k) {
      push(0);
    }
  }
  if (keep >= 0 && keep < n && digits[static_cast<std::size_t>(keep)] >= '5') {
    if (v == kMax) {
      fail("a value that fits int64 nanoseconds");
    }
    ++v;
  }
  return negative ? -static_cast<std::int64_t>(v) : static_cast<std::int64_t>(v);
}

std::int64_t seconds_to_ns(double seconds, const LineRef& at, std::string_view what) {
  const double ns = seconds * 1e9;
  if (!std::isfinite(ns) || std::fabs(ns) >= 9.2e18) {
    throw_format_error(at, std::string(what) + " (a time that fits int64 nanoseconds)",
                       std::to_string(seconds));
  }
  return std::llround(ns);
}

}  // namespace dvs::core
