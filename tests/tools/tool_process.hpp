#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

// Runs a tool binary as a user would and returns its exit status and output, for the tests of
// the command lines. Every test folder is unique per process (two runs never collide).
namespace dvs::tools::testing {

struct ToolRun {
  int status = -1;  // the exit status; -1 when it did not exit (a crash)
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// A fresh folder under the system temp dir named after the running test and this process.
inline std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = std::filesystem::temp_directory_path() /
                   ("dvs_tools_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
                    std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline ToolRun run_tool(const std::string& exe, const std::vector<std::string>& args,
                        const std::filesystem::path& dir) {
  const auto out_file = dir / ".tool_stdout.txt";
  const auto err_file = dir / ".tool_stderr.txt";
  std::fflush(stdout);  // else the child writes the parent's buffered lines again
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<std::string> copy = args;
    std::string name = exe;
    std::vector<char*> argv{name.data()};
    for (auto& a : copy) {
      argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    if (!freopen(err_file.c_str(), "w", stderr) || !freopen(out_file.c_str(), "w", stdout)) {
      ::_exit(127);
    }
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ToolRun r;
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out_file);
  r.err = slurp(err_file);
  return r;
}

// "args..." as one line, for failure messages.
inline std::string joined(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) {
    s += a + " ";
  }
  return s;
}

}  // namespace dvs::tools::testing
