// Never lose a file: same-file refusals, the overwrite policy, unique temporary names, cleanup on
// errors and signals, and a full disk that leaves the old output intact.
#include "dvs/video/output_file.hpp"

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

TEST(SameFile, AnOutputThatIsAnInputIsRefused) {
  const auto dir = testing::scratch("same_file");
  put(dir / "in.mp4", "video");
  fs::create_directories(dir / "sub");
  fs::create_symlink(dir / "in.mp4", dir / "link.mp4");
  fs::create_hard_link(dir / "in.mp4", dir / "hard.mp4");
  const std::vector<NamedPath> ins{{"input video", dir / "in.mp4"}};
  for (const fs::path& out : {dir / "in.mp4", dir / "sub" / ".." / "in.mp4", dir / "link.mp4",
                              dir / "hard.mp4", dir / "." / "in.mp4"}) {
    EXPECT_THROW(check_distinct_files(ins, {{"output", out}}), OutputRefused) << out;
  }
  EXPECT_NO_THROW(check_distinct_files(ins, {{"output", dir / "out.mp4"}, {"csv", ""}}));
  // Two outputs that are one file, whether or not it exists yet.
  EXPECT_THROW(check_distinct_files(
                   ins, {{"output", dir / "o.mp4"}, {"--side-by-side", dir / "sub/../o.mp4"}}),
               OutputRefused);
  try {
    check_distinct_files(ins, {{"--path-csv output", dir / "in.mp4"}});
  } catch (const OutputRefused& e) {
    EXPECT_NE(std::string(e.what()).find("--path-csv output"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("input video"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(dir / "in.mp4"), "video");
  fs::remove_all(dir);
}

TEST(OutputFile, ExistingTargetsFollowThePolicy) {
  const auto dir = testing::scratch("policy");
  put(dir / "old.csv", "old");
  EXPECT_THROW(OutputFile(dir / "old.csv", Overwrite::kRefuse), OutputRefused);
  EXPECT_THROW(OutputFile(dir / "old.csv", Overwrite::kNever), OutputRefused);
  EXPECT_EQ(hidden_files(dir), 0);
  write_file_safely(dir / "old.csv", "new", Overwrite::kYes);
  EXPECT_EQ(slurp(dir / "old.csv"), "new");
  // A target that appears during the run is kept unless -y.
  {
    OutputFile f(dir / "late.csv", Overwrite::kRefuse);
    f.write_all("mine", 4);
    put(dir / "late.csv", "theirs");
    EXPECT_THROW(f.commit(), OutputRefused);
  }
  EXPECT_EQ(slurp(dir / "late.csv"), "theirs");
  EXPECT_EQ(hidden_files(dir), 0);
  fs::remove_all(dir);
}

TEST(OutputFile, TwoWritersOfOneTargetNeverShareATemporaryFile) {
  const auto dir = testing::scratch("two_writers");
  OutputFile a(dir / "x.csv", Overwrite::kYes);
  OutputFile b(dir / "x.csv", Overwrite::kYes);
  EXPECT_NE(a.temporary_path(), b.temporary_path());
  a.write_all("aaaa", 4);
  b.write_all("bb", 2);
  a.commit();
  EXPECT_EQ(slurp(dir / "x.csv"), "aaaa");
  b.commit();
  EXPECT_EQ(slurp(dir / "x.csv"), "bb");  // one whole file or the other, never a mix
  EXPECT_EQ(hidden_files(dir), 0);
  fs::remove_all(dir);
}

TEST(OutputFile, ErrorsNameTheCause) {
  const auto dir = testing::scratch("causes");
  auto message = [](const fs::path& p) {
    try {
      OutputFile f(p, Overwrite::kYes);
    } catch (const VideoError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(dir / "no" / "x.csv").find("no such folder"), std::string::npos);
  fs::create_directories(dir / "d.csv");
  EXPECT_NE(message(dir / "d.csv").find("is a folder"), std::string::npos);
  if (::geteuid() != 0) {  // root writes anywhere
    fs::create_directories(dir / "ro");
    fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_NE(message(dir / "ro" / "x.csv").find("Permission denied"), std::string::npos)
        << message(dir / "ro" / "x.csv");
    fs::permissions(dir / "ro", fs::perms::owner_all);
  }
  fs::remove_all(dir);
}

// SIGTERM / SIGINT in the middle of a write remove the temporary file (checked in a child).
TEST(OutputFile, SignalsRemoveTheTemporaryFile) {
  const auto dir = testing::scratch("signals");
  for (int sig : {SIGTERM, SIGINT}) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      OutputFile f(dir / "out.csv", Overwrite::kYes);
      f.write_all("partial", 7);
      ::raise(sig);
      ::_exit(0);  // not reached
    }
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << status;
    EXPECT_FALSE(fs::exists(dir / "out.csv"));
    EXPECT_EQ(hidden_files(dir), 0) << "signal " << sig;
  }
  fs::remove_all(dir);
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
  } catch (const VideoError& e) {
    const std::string m = e.what();
    if (m.find("No space left") == std::string::npos && m.find("too large") == std::string::npos)
      return "unexpected message: " + m;
    return {};
  }
  return "no error on a full disk";
}

TEST(OutputFile, FullDiskKeepsTheOldOutputIntact_Tmpfs) {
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
TEST(OutputFile, FullDiskKeepsTheOldOutputIntact_FileSizeLimit) {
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
