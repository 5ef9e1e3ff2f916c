// dvs_run's refusals: every output that would replace an input, another output or an existing
// file is refused with exit status 2 before any work, and the input is left byte for byte.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.hpp"

namespace dvs::video {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct RunOutcome {
  int status = -1;
  std::string err;
};

RunOutcome dvs_run(const std::vector<std::string>& args, const fs::path& dir) {
  const fs::path err_file = dir / "stderr.txt";
  std::fflush(stdout);  // else the child's freopen writes the parent's buffered lines again
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string exe = DVS_RUN_EXE;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    if (!freopen(err_file.c_str(), "w", stderr) || !freopen("/dev/null", "w", stdout))
      ::_exit(127);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  RunOutcome r;
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err_file);
  return r;
}

TEST(DvsRunOutputs, RefusalsExitTwoAndLeaveTheInputUnchanged) {
  const auto dir = testing::scratch("dvs_run_refuse");
  const fs::path in = dir / "in.mp4";
  // The refusals come before the input is even opened, so any bytes will do.
  std::string bytes(4096, '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i)
    bytes[i] = static_cast<char>(i * 7 + 3);
  std::ofstream(in, std::ios::binary) << bytes;
  fs::create_directories(dir / "sub");
  fs::create_symlink(in, dir / "link.mp4");
  std::ofstream(dir / "old.mp4") << "old output";
  const std::string i = in.string();
  const std::string d = dir.string();
  const std::vector<std::vector<std::string>> cases{
      {i, "-o", i},
      {i, "-o", d + "/sub/../in.mp4"},
      {i, "-o", d + "/link.mp4", "-y"},
      {i, "-o", d + "/out.mp4", "--path-csv", i},
      {i, "-o", d + "/out.mp4", "--side-by-side", i, "-y"},
      {i, "-o", d + "/out.mp4", "--plot", i},
      {i, "-o", d + "/out.mp4", "--side-by-side", d + "/out.mp4"},
      {i, "-o", d + "/out.mp4", "--path-csv", d + "/p.csv", "--plot", d + "/sub/../p.csv"},
      {i, "-o", d + "/old.mp4"},
      {i, "-o", d + "/old.mp4", "-n"},
      {i, "-o", d + "/out.mp4", "--path-csv", d + "/old.mp4"},
  };
  for (const auto& args : cases) {
    std::string line;
    for (const auto& a : args)
      line += a + " ";
    const RunOutcome r = dvs_run(args, dir);
    EXPECT_EQ(r.status, 2) << line << "\n" << r.err;
    EXPECT_NE(r.err.find("error"), std::string::npos) << line << "\n" << r.err;
    EXPECT_EQ(slurp(in), bytes) << line;
    EXPECT_EQ(slurp(dir / "old.mp4"), "old output") << line;
    EXPECT_FALSE(fs::exists(dir / "out.mp4")) << line;
  }
  // Bad outputs name the cause, before the input is opened (it is not even a video here).
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad{
      {{i, "-o", d + "/missing/out.mp4"}, "no such folder"},
      {{i, "-o", d + "/sub"}, "is a folder"},
      {{i, "-o", d + "/out.xyz"}, "unknown video container"},
      {{i, "-o", d + "/out.mp4", "--side-by-side", d + "/sbs.xyz"}, "unknown video container"},
      {{i, "-o", d + "/out.mp4", "--preset", "fastest"}, "unknown libx264 preset 'fastest'"},
      {{i, "-o", d + "/out.mp4", "--codec", "vp9"}, "unknown codec 'vp9'"},
      {{i, "-o", d + "/out.mp4", "--codec", "mp4v", "--pix-fmt", "yuv420p10le"}, "cannot encode"},
  };
  for (const auto& [args, cause] : bad) {
    const RunOutcome r = dvs_run(args, dir);
    EXPECT_NE(r.status, 0) << cause;
    EXPECT_NE(r.err.find(cause), std::string::npos) << r.err;
    EXPECT_EQ(slurp(in), bytes);
    EXPECT_FALSE(fs::exists(dir / "out.mp4"));
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dvs::video
