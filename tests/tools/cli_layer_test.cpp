// The command-line layer every tool uses: validators, exit statuses, messages naming the
// option, --version, --opt=value, the last of a repeated option, --config files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dvs/engine/simd/level.hpp"
#include "dvs/tools/cli.hpp"
#include "dvs/version.hpp"

namespace dvs::tools {
namespace {

std::string check(const CLI::Validator& v, std::string text) {
  return v(text);
}

TEST(ToolCli, NumberValidatorRefusesNonFiniteAndOutOfRange) {
  const CLI::Validator v = number_in(1, 1e6);
  EXPECT_EQ(check(v, "1"), "");
  EXPECT_EQ(check(v, "1e6"), "");
  EXPECT_EQ(check(v, "1511.8"), "");
  for (const char* bad : {"1e-9", "0", "-5", "1e6000", "nan", "inf", "-inf", "", "12px", "1,5"}) {
    const std::string msg = check(v, bad);
    EXPECT_NE(msg, "") << bad;
    EXPECT_NE(msg.find("[1, 1e+06]"), std::string::npos) << msg;
  }
}

TEST(ToolCli, IntegerValidatorRefusesFractionsAndOutOfRange) {
  const CLI::Validator v = integer_in(0, 1024);
  EXPECT_EQ(check(v, "0"), "");
  EXPECT_EQ(check(v, "1024"), "");
  for (const char* bad : {"-5", "1025", "1.5", "1e3", "99999999999999999999999", "", "two"}) {
    EXPECT_NE(check(v, bad), "") << bad;
  }
}

// Runs `parse` on a small app the way a tool does.
struct Parsed {
  std::optional<int> status;
  std::string out, err;
  double focal = 0;
  int threads = -1;
  std::string name;
  bool flag = false;
};

Parsed parse_line(std::vector<std::string> args, const std::function<void()>& extra = {}) {
  Parsed p;
  CLI::App app;
  configure(app, "dvs_test", "usage: dvs_test [options]\n");
  add_number(app, "--focal", p.focal, 1, 1e6);
  add_number(app, "--threads", p.threads, 0, 1024);
  app.add_option("--name", p.name);
  app.add_flag("--flag", p.flag);
  std::vector<char*> argv;
  std::string exe = "dvs_test";
  argv.push_back(exe.data());
  for (auto& a : args) {
    argv.push_back(a.data());
  }
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  p.status = parse(app, static_cast<int>(argv.size()), argv.data(), extra);
  p.out = ::testing::internal::GetCapturedStdout();
  p.err = ::testing::internal::GetCapturedStderr();
  return p;
}

TEST(ToolCli, UsageErrorsExitTwoNamingTheOption) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--focal", "1e-9"}, "--focal"},
      {{"--focal=nan"}, "--focal"},
      {{"--threads", "-5"}, "--threads"},
      {{"--threads"}, "--threads"},
      {{"--bogus"}, "unknown option --bogus"},
      {{"--focal", "5", "stray"}, "unexpected argument stray"},
  };
  for (const auto& [args, needle] : cases) {
    const Parsed p = parse_line(args);
    ASSERT_TRUE(p.status) << needle;
    EXPECT_EQ(*p.status, 2) << needle;
    EXPECT_NE(p.err.find("dvs_test: error: "), std::string::npos) << p.err;
    EXPECT_NE(p.err.find(needle), std::string::npos) << p.err;
    EXPECT_NE(p.err.find("(see dvs_test --help)"), std::string::npos) << p.err;
  }
  const Parsed checked = parse_line({}, [] { throw UsageError("no input"); });
  ASSERT_TRUE(checked.status);
  EXPECT_EQ(*checked.status, 2);
  EXPECT_NE(checked.err.find("dvs_test: error: no input"), std::string::npos) << checked.err;
}

TEST(ToolCli, ValuesInlineAndTheLastRepeatWins) {
  const Parsed p = parse_line({"--focal=1200", "--threads", "2", "--threads=3", "--flag"});
  EXPECT_FALSE(p.status);
  EXPECT_EQ(p.focal, 1200);
  EXPECT_EQ(p.threads, 3);
  EXPECT_TRUE(p.flag);
}

TEST(ToolCli, HelpAndVersionExitZero) {
  const Parsed help = parse_line({"-h"});
  ASSERT_TRUE(help.status);
  EXPECT_EQ(*help.status, 0);
  EXPECT_EQ(help.out.rfind("usage: dvs_test [options]\n", 0), 0u) << help.out;
  EXPECT_NE(help.out.find("--config FILE"), std::string::npos);
  EXPECT_NE(help.out.find("--version"), std::string::npos);
  const Parsed version = parse_line({"--version"});
  ASSERT_TRUE(version.status);
  EXPECT_EQ(*version.status, 0);
  const std::string expected = std::string("dvs_test ") + kVersion + " (git " + kGitRevision +
                               ", SIMD " + std::string(simd::level_name(simd::best_level())) +
                               ")\n";
  EXPECT_EQ(version.out, expected);
  EXPECT_EQ(version_line("dvs_test") + "\n", expected);
  EXPECT_NE(std::string(kGitRevision), "");
}

TEST(ToolCli, ConfigFileGivesOptionsAndTheCommandLineWins) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("dvs_tools_cli_config_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = (dir / "opts.ini").string();
  std::ofstream(file) << "# a comment\nfocal = 1500\nthreads = 4\nname = \"a b\"\nflag = true\n";
  const Parsed p = parse_line({"--config", file, "--threads", "1"});
  EXPECT_FALSE(p.status) << p.err;
  EXPECT_EQ(p.focal, 1500);
  EXPECT_EQ(p.threads, 1);
  EXPECT_EQ(p.name, "a b");
  EXPECT_TRUE(p.flag);
  // A bad value in the file is a usage error naming the option too.
  std::ofstream(file) << "focal = 1e-9\n";
  const Parsed bad = parse_line({"--config", file});
  ASSERT_TRUE(bad.status);
  EXPECT_EQ(*bad.status, 2);
  EXPECT_NE(bad.err.find("--focal"), std::string::npos) << bad.err;
  const Parsed missing = parse_line({"--config", (dir / "none.ini").string()});
  ASSERT_TRUE(missing.status);
  EXPECT_EQ(*missing.status, 2);
  EXPECT_NE(missing.err.find("none.ini"), std::string::npos) << missing.err;
  std::filesystem::remove_all(dir);
}

// Issue 32: a key that is none of the tool's options (a typo, another tool's option, a section, a
// binary file's bytes) is a usage error naming it, not silently skipped; a known one still works.
TEST(ToolCli, UnknownConfigKeysAreUsageErrorsNamingTheKey) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("dvs_tools_cli_keys_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = (dir / "opts.toml").string();
  const std::vector<std::pair<std::string, std::string>> cases{
      {"frobnicate = 3\n", "unknown option 'frobnicate'"},
      {"focal = 1500\nmax_frames = 3\n", "unknown option 'max_frames' (did you mean max-frames?)"},
      {"input = \"a.mp4\"\n", "unknown option 'input' (the input is given on the command line)"},
      {"[run]\nfocal = 1500\n", "a section [run]"},
      {std::string("\x01\x02\xff = 1\n", 9), "unknown option '\\x01\\x02\\xff'"},
  };
  for (const auto& [text, needle] : cases) {
    std::ofstream(file, std::ios::binary) << text;
    double focal = 0;
    long max_frames = 0;
    CLI::App app;
    configure(app, "dvs_test", "usage: dvs_test [options]\n");
    add_number(app, "--focal", focal, 1, 1e6);
    add_number(app, "--max-frames", max_frames, 1, 1e9);
    std::vector<std::string> args{"dvs_test", "--config", file};
    std::vector<char*> argv;
    for (auto& a : args)
      argv.push_back(a.data());
    ::testing::internal::CaptureStderr();
    const std::optional<int> status = parse(app, static_cast<int>(argv.size()), argv.data());
    const std::string err = ::testing::internal::GetCapturedStderr();
    ASSERT_TRUE(status) << needle;
    EXPECT_EQ(*status, 2) << needle;
    EXPECT_NE(err.find(file + ": " + needle), std::string::npos) << err;
  }
  std::ofstream(file) << "focal = 1500\nmax-frames = 7\n";
  // Another tool's option (parse_line's app has no --max-frames) is refused the same way.
  const Parsed other = parse_line({"--config", file, "--threads", "1"});
  ASSERT_TRUE(other.status) << other.err;
  EXPECT_EQ(*other.status, 2);
  EXPECT_NE(other.err.find("unknown option 'max-frames'"), std::string::npos) << other.err;
  std::filesystem::remove_all(dir);
}

// "-o=FILE" gives FILE, as "--output=FILE" does (it gave "=FILE": issue 32's -o=-out.mp4).
TEST(ToolCli, AShortOptionsEqualsSignOnlySeparates) {
  for (const auto& [arg, expected] :
       std::vector<std::pair<std::string, std::string>>{{"-o=-out.mp4", "-out.mp4"},
                                                        {"-o=x.mp4", "x.mp4"},
                                                        {"--output=y.mp4", "y.mp4"},
                                                        {"-oz.mp4", "z.mp4"}}) {
    CLI::App app;
    configure(app, "dvs_test", "usage: dvs_test [options]\n");
    std::string out;
    app.add_option("-o,--output", out);
    std::vector<std::string> args{"dvs_test", arg};
    std::vector<char*> argv;
    for (auto& a : args)
      argv.push_back(a.data());
    EXPECT_FALSE(parse(app, static_cast<int>(argv.size()), argv.data())) << arg;
    EXPECT_EQ(out, expected) << arg;
  }
}

TEST(ToolCli, RunToolMapsUsageErrorsToTwoAndFailuresToOne) {
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(run_tool("dvs_test", [] { return 0; }), 0);
  EXPECT_EQ(run_tool("dvs_test", []() -> int { throw UsageError("--x and --y contradict"); }), 2);
  EXPECT_EQ(run_tool("dvs_test", []() -> int { throw std::runtime_error("disk full"); }), 1);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("dvs_test: error: --x and --y contradict (see dvs_test --help)"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("dvs_test: error: disk full\n"), std::string::npos) << err;
}

}  // namespace
}  // namespace dvs::tools
