// VideoWriter keeps the never-lose-a-file rules (dvs/core/io/output_file.hpp, tested in
// tests/core/io): a full disk in the middle of an encode leaves the old output intact.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dvs/video/video_io.hpp"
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

void put(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

int hidden_files(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    n += e.path().filename().string().rfind(".", 0) == 0 ? 1 : 0;
  return n;
}

// Writes a noisy clip (large, incompressible) to `target` over `old`: expects an error and the old
// file intact, no temporary file left. Returns a failure description, empty on success.
std::string write_until_full(const fs::path& target) {
  EncodeOptions eo;
  eo.crf = 0;
  eo.preset = "ultrafast";
  try {
    VideoWriter w(target, {256, 256}, 30.0, eo);
    cv::Mat noise(256, 256, CV_8UC3);
    for (int i = 0; i < 200; ++i) {
      cv::randu(noise, 0, 255);
      w.write(noise);
    }
    w.close();
  } catch (const std::runtime_error& e) {  // VideoError or core::OutputError
    const std::string m = e.what();
    if (m.find("No space left") == std::string::npos && m.find("too large") == std::string::npos)
      return "unexpected message: " + m;
    return {};
  }
  return "no error on a full disk";
}

TEST(VideoWriterFullDisk, KeepsTheOldOutputIntact_Tmpfs) {
  const auto dir = testing::scratch("tmpfs");
  if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=1m") != 0) {
    fs::remove_all(dir);
    GTEST_SKIP() << "cannot mount a tmpfs here (needs CAP_SYS_ADMIN)";
  }
  put(dir / "out.mp4", "the old output");
  const std::string failure = write_until_full(dir / "out.mp4");
  EXPECT_EQ(failure, "");
  EXPECT_EQ(slurp(dir / "out.mp4"), "the old output");
  EXPECT_EQ(hidden_files(dir), 0);
  ::umount(dir.c_str());
  fs::remove_all(dir);
}

// The same with a file-size limit (RLIMIT_FSIZE, EFBIG), which needs no privileges: in a child.
TEST(VideoWriterFullDisk, KeepsTheOldOutputIntact_FileSizeLimit) {
  const auto dir = testing::scratch("fsize");
  put(dir / "out.mp4", "the old output");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit lim{1 << 20, 1 << 20};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    const std::string failure = write_until_full(dir / "out.mp4");
    if (!failure.empty())
      std::fprintf(stderr, "%s\n", failure.c_str());
    ::_exit(failure.empty() ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  EXPECT_EQ(slurp(dir / "out.mp4"), "the old output");
  EXPECT_EQ(hidden_files(dir), 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dvs::video
