#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "dvs/core/io/output_file.hpp"

// One command-line style for every dvs tool, on CLI11:
//   -h/--help prints the tool's own text and the common options, --version prints
//   "<tool> <version> (git <revision>, SIMD <level>)", --config FILE reads options from a file,
//   --opt=value works everywhere, the last of a repeated single-value option wins, every
//   numeric option is range-checked, and every usage error names the option and exits with 2.
namespace dvs::tools {

// "<tool> 0.1.0 (git 1a2b3c4, SIMD avx2)".
std::string version_line(const std::string& tool);

// A usage error found after parsing (a missing input, options that do not go together):
// run_tool turns it into exit status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The common options and texts on `app`. `help` is the tool's own --help text (usage, what it
// does, its options); the common options and the --config file format are appended to it.
void configure(CLI::App& app, const std::string& tool, const std::string& help);

// Parses the command line, then runs `check` (the tool's checks across options, which throw
// UsageError). Returns the exit status when the program must stop now: 0 after --help or
// --version (printed to stdout), 2 after a usage error (printed to stderr as
// "<tool>: error: ... (see <tool> --help)"); nothing when it should go on.
std::optional<int> parse(CLI::App& app, int argc, char** argv,
                         const std::function<void()>& check = {});

// Runs `body`, turning a UsageError into exit status 2 and any other exception into 1, each
// printed as "<tool>: error: ...".
int run_tool(const std::string& tool, const std::function<int()>& body);

// The --config files given (after parsing): inputs, which no output may replace.
std::vector<std::string> config_files(const CLI::App& app);

// -y/--overwrite and -n, the same on every tool (dvs/core/io/output_file.hpp's rules): an
// existing output is replaced only with -y, never with -n, and refused by default.
struct OverwriteFlags {
  bool yes = false;
  bool never = false;
  // Throws UsageError when both were given.
  core::Overwrite policy() const;
};
void add_overwrite_flags(CLI::App& app, OverwriteFlags& flags);

// Validators. Both refuse NaN and infinity, name the range and quote what was given.
CLI::Validator number_in(double lo, double hi);         // a finite number in [lo, hi]
CLI::Validator integer_in(long long lo, long long hi);  // a whole number in [lo, hi]

template <class T>
struct NumberType {
  using type = T;
};
template <class T>
struct NumberType<std::optional<T>> {
  using type = T;
};

// An option holding a number (or an optional one), checked against [lo, hi]: integer_in for
// integer types, number_in for floating-point ones.
template <class T>
CLI::Option* add_number(CLI::App& app, const std::string& name, T& value, double lo, double hi) {
  using N = typename NumberType<T>::type;
  static_assert(std::is_arithmetic_v<N>);
  CLI::Option* o = app.add_option(name, value);
  if constexpr (std::is_integral_v<N>) {
    o->check(integer_in(static_cast<long long>(lo), static_cast<long long>(hi)));
  } else {
    o->check(number_in(lo, hi));
  }
  return o;
}

}  // namespace dvs::tools
