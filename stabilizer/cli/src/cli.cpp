#include "dvs/tools/cli.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>
#include <vector>

#include "dvs/engine/io/bounded_read.hpp"
#include "dvs/engine/simd/level.hpp"
#include "dvs/version.hpp"

namespace dvs::tools {
namespace {

constexpr const char* kCommonHelp = R"(
Common options:
  --config FILE         read options from FILE: one "name = value" a line, the name being the
                        long option without its dashes (focal = 1200); flags take true or false;
                        a repeatable option takes a list, paper = ["a", "b"]; # starts a
                        comment; an option also given on the command line keeps that value;
                        a name that is not an option of this tool, or a [section], is an
                        error; at most 1 MiB
  --version             print the version, git revision and SIMD level, then exit
  -h, --help            print this text, then exit
Values may be given as "--opt value" or "--opt=value". Exit status: 0 on success, 2 on a
usage error (the option is named), 1 when the work itself fails.
)";

std::string shown(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// A name from a config file as it can be printed: control and non-ASCII bytes as \xNN, at most
// 60 characters (a binary file's "names" are its bytes).
std::string printable(const std::string& name) {
  std::string out;
  for (const char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    }
    if (out.size() > 60) {
      return out + "...";
    }
  }
  return out;
}

constexpr engine::io::ReadLimit kConfigLimit{"--config file", 1u << 20};

// CLI11's TOML reader behind a bounded read: every --config file is a regular file of at most
// 1 MiB, checked by name before CLI11's stream is read (no --config /dev/zero without end). Every
// key must name one of the tool's options: CLI11 skips the others, so a typo (max_frames for
// max-frames) or another tool's option would be ignored without a word.
class BoundedConfig : public CLI::ConfigTOML {
 public:
  explicit BoundedConfig(const CLI::App& app) : app_(app) {}
  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override {
    try {
      for (const std::string& name : app_.get_config_ptr()->as<std::vector<std::string>>()) {
        engine::io::check_input_file(name, kConfigLimit);
      }
    } catch (const engine::io::InputError& e) {
      throw CLI::FileError(e.what());
    }
    std::string text(kConfigLimit.max_bytes + 1, '\0');
    input.read(text.data(), static_cast<std::streamsize>(text.size()));
    text.resize(static_cast<std::size_t>(input.gcount()));
    if (text.size() > kConfigLimit.max_bytes) {
      throw CLI::FileError("a --config file grew past 1 MiB while it was read");
    }
    std::istringstream bounded(text);
    std::vector<CLI::ConfigItem> items = CLI::ConfigTOML::from_config(bounded);
    for (const CLI::ConfigItem& item : items) {
      check_known(item);
    }
    return items;
  }

 private:
  std::string files() const {
    std::string names;
    for (const std::string& name : app_.get_config_ptr()->as<std::vector<std::string>>()) {
      names += (names.empty() ? "" : ", ") + name;
    }
    return names;
  }

  void check_known(const CLI::ConfigItem& item) const {
    if (!item.parents.empty() || item.name == "++" || item.name == "--") {
      const std::string section = item.parents.empty() ? item.name : item.parents.front();
      throw CLI::FileError(files() + ": a section [" + printable(section) +
                           "]: --config files have none; write every option at the top level "
                           "as name = value");
    }
    const std::string& name = item.name;
    if (app_.get_option_no_throw("--" + name) ||
        (name.size() == 1 && app_.get_option_no_throw("-" + name))) {
      return;
    }
    std::string hint =
        " (a line is name = value, the name a long option of this tool without its "
        "dashes, e.g. focal = 1200)";
    std::string dashed = name;
    std::replace(dashed.begin(), dashed.end(), '_', '-');
    if (dashed != name && app_.get_option_no_throw("--" + dashed)) {
      hint = " (did you mean " + dashed + "?)";
    } else if (name == "input" || name == "INPUT") {
      hint = " (the input is given on the command line)";
    }
    throw CLI::FileError(files() + ": unknown option '" + printable(name) + "'" + hint);
  }

  const CLI::App& app_;
};

void usage_message(const std::string& tool, const std::string& what) {
  std::cerr << tool << ": error: " << what << " (see " << tool << " --help)\n";
}

}  // namespace

std::string version_line(const std::string& tool) {
  return tool + " " + kVersion + " (git " + kGitRevision + ", SIMD " +
         std::string(simd::level_name(simd::best_level())) + ")";
}

CLI::Validator number_in(double lo, double hi) {
  const std::string range = "[" + shown(lo) + ", " + shown(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        const char* begin = text.c_str();
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(begin, &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || errno == ERANGE) {
          return "expected a number in " + range + ", got '" + text + "'";
        }
        if (!(v >= lo && v <= hi)) {
          return "expected a number in " + range + ", got " + text;
        }
        return {};
      },
      "NUMBER in " + range);
}

CLI::Validator integer_in(long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        const char* begin = text.c_str();
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(begin, &end, 10);
        if (text.empty() || *end != '\0' || errno == ERANGE) {
          return "expected a whole number in " + range + ", got '" + text + "'";
        }
        if (v < lo || v > hi) {
          return "expected a whole number in " + range + ", got " + text;
        }
        return {};
      },
      "INTEGER in " + range);
}

void configure(CLI::App& app, const std::string& tool, const std::string& help) {
  app.name(tool);
  const std::string text = help + kCommonHelp;
  app.formatter_fn([text](const CLI::App*, std::string, CLI::AppFormatMode) { return text; });
  app.set_version_flag("--version", version_line(tool));
  app.set_config("--config", "", "read options from FILE");
  app.config_formatter(std::make_shared<BoundedConfig>(app));
  // Scripts append options to override earlier ones: the last of a repeated one wins.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
}

std::optional<int> parse(CLI::App& app, int argc, char** argv, const std::function<void()>& check) {
  // "-o=FILE" is CLI11's -o with the value "=FILE" (issue 32: -o=-out.mp4 wrote "=-out.mp4"); the
  // '=' only separates, as in --output=FILE, so it becomes -oFILE.
  std::vector<std::string> args(argv, argv + argc);
  for (std::size_t i = 1; i < args.size() && args[i] != "--"; ++i) {
    std::string& a = args[i];
    if (a.size() > 3 && a[0] == '-' && std::isalpha(static_cast<unsigned char>(a[1])) &&
        a[2] == '=') {
      a.erase(2, 1);
    }
  }
  std::vector<char*> pointers;
  for (std::string& a : args) {
    pointers.push_back(a.data());
  }
  // --config files are checked before CLI11 opens them: it reports a folder as "not readable
  // (missing?)" and blocks opening a FIFO.
  for (std::size_t i = 1; i < args.size() && args[i] != "--"; ++i) {
    const std::string& a = args[i];
    const bool split = a == "--config" && i + 1 < args.size();
    if (!split && a.rfind("--config=", 0) != 0)
      continue;
    try {
      engine::io::check_input_file(split ? args[i + 1] : a.substr(9), kConfigLimit);
    } catch (const engine::io::InputError& e) {
      usage_message(app.get_name(), e.what());
      return 2;
    }
  }
  try {
    app.parse(static_cast<int>(pointers.size()), pointers.data());
    if (check) {
      check();
    }
    return std::nullopt;
  } catch (const UsageError& e) {
    usage_message(app.get_name(), e.what());
    return 2;
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForVersion& e) {
    std::cout << e.what() << "\n";
    return 0;
  } catch (const CLI::ExtrasError&) {
    std::string unknown, unexpected;
    for (const std::string& arg : app.remaining()) {
      std::string& list = !arg.empty() && arg[0] == '-' ? unknown : unexpected;
      list += (list.empty() ? "" : ", ") + arg;
    }
    usage_message(app.get_name(), !unknown.empty() ? "unknown option " + unknown
                                                   : "unexpected argument " + unexpected);
    return 2;
  } catch (const CLI::ParseError& e) {
    usage_message(app.get_name(), e.what());
    return 2;
  }
}

std::vector<std::string> config_files(const CLI::App& app) {
  const CLI::Option* config = app.get_config_ptr();
  return config && config->count() > 0 ? config->as<std::vector<std::string>>()
                                       : std::vector<std::string>{};
}

core::Overwrite OverwriteFlags::policy() const {
  if (yes && never) {
    throw UsageError("-y and -n contradict each other");
  }
  return yes ? core::Overwrite::kYes : never ? core::Overwrite::kNever : core::Overwrite::kRefuse;
}

void add_overwrite_flags(CLI::App& app, OverwriteFlags& flags) {
  app.add_flag("-y,--overwrite", flags.yes);
  app.add_flag("-n", flags.never);
}

int run_tool(const std::string& tool, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    usage_message(tool, e.what());
    return 2;
  } catch (const core::OutputRefused& e) {
    // An output refused before any work (it is an input, exists without -y, is a device).
    std::cerr << tool << ": error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << tool << ": error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace dvs::tools
