// Never lose a file: same-file refusals, the overwrite policy, only regular files replaced, unique
// temporary names with the owner's pid, cleanup on errors and on every fatal signal, dead owners'
// temporaries removed, errno in the messages (full disk, read-only folder, long names).
#include "dvs/core/io/output_file.hpp"

#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace dvs::core {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed at the end (and unmounted if a tmpfs was put there).
class Scratch {
 public:
  Scratch() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("dvs_io_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~Scratch() {
    if (mounted_) {
      ::umount(path_.c_str());
    }
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }
  // A tmpfs of `options` over the folder; false where mounting needs privileges we lack.
  bool mount_tmpfs(const std::string& options, unsigned long flags = 0) {
    mounted_ = ::mount("tmpfs", path_.c_str(), "tmpfs", flags, options.c_str()) == 0;
    return mounted_;
  }

 private:
  fs::path path_;
  bool mounted_ = false;
};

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

template <typename Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const OutputError& e) {
    return e.what();
  }
  return "no error";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(SameFile, AnOutputThatIsAnInputIsRefused) {
  Scratch dir;
  put(dir / "in.mp4", "video");
  fs::create_directories(dir / "sub");
  fs::create_symlink(dir / "in.mp4", dir / "link.mp4");
  fs::create_hard_link(dir / "in.mp4", dir / "hard.mp4");
  const std::vector<NamedPath> ins{{"input video", dir / "in.mp4"}};
  for (const fs::path& out : {dir / "in.mp4", dir / "sub/../in.mp4", dir / "link.mp4",
                              dir / "hard.mp4", dir / "./in.mp4"}) {
    EXPECT_THROW(check_distinct_files(ins, {{"output", out}}), OutputRefused) << out;
  }
  EXPECT_NO_THROW(check_distinct_files(ins, {{"output", dir / "out.mp4"}, {"csv", ""}}));
  // Two outputs that are one file, whether or not it exists yet.
  EXPECT_THROW(check_distinct_files(
                   ins, {{"output", dir / "o.mp4"}, {"--side-by-side", dir / "sub/../o.mp4"}}),
               OutputRefused);
  const std::string m = error_of([&] {
    check_distinct_files(ins, {{"--path-csv", dir / "in.mp4"}});
  });
  EXPECT_TRUE(contains(m, "--path-csv") && contains(m, "input video")) << m;
  EXPECT_EQ(slurp(dir / "in.mp4"), "video");
}

TEST(OutputFile, ExistingTargetsFollowThePolicy) {
  Scratch dir;
  put(dir / "old.csv", "old");
  EXPECT_THROW(OutputFile(dir / "old.csv", Overwrite::kRefuse), OutputRefused);
  EXPECT_THROW(OutputFile(dir / "old.csv", Overwrite::kNever), OutputRefused);
  EXPECT_EQ(hidden_files(dir.path()), 0);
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
  EXPECT_EQ(hidden_files(dir.path()), 0);
}

TEST(OutputFile, TemporaryNamesAreUniqueAndCarryTheOwnersPid) {
  Scratch dir;
  OutputFile a(dir / "w.dvsw", Overwrite::kYes);
  OutputFile b(dir / "w.dvsw", Overwrite::kYes);
  EXPECT_NE(a.temporary_path(), b.temporary_path());
  const std::string name = a.temporary_path().filename().string();
  EXPECT_EQ(name.rfind(".w.dvs-" + std::to_string(::getpid()) + "-", 0), 0u) << name;
  EXPECT_EQ(a.temporary_path().extension(), ".dvsw");
  a.write_all("aaaa", 4);
  b.write_all("bb", 2);
  a.commit();
  EXPECT_EQ(slurp(dir / "w.dvsw"), "aaaa");
  b.commit();
  EXPECT_EQ(slurp(dir / "w.dvsw"), "bb");  // one whole file or the other, never a mix
  EXPECT_EQ(hidden_files(dir.path()), 0);
}

// Devices, FIFOs, sockets and links to them are never replaced, with -y neither; the message says
// what the node is instead of suggesting -y.
TEST(OutputFile, OnlyRegularFilesAreReplaced) {
  Scratch dir;
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  fs::create_symlink(dir / "fifo", dir / "to_fifo");
  fs::create_symlink("/dev/null", dir / "to_null");
  const int sock = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(sock, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::string sock_path = (dir / "sock").string();
  ASSERT_LT(sock_path.size(), sizeof addr.sun_path);
  std::memcpy(addr.sun_path, sock_path.c_str(), sock_path.size() + 1);
  ASSERT_EQ(::bind(sock, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const std::vector<std::pair<fs::path, std::string>> nodes{
      {"/dev/null", "character device"},     {dir / "fifo", "FIFO"},   {dir / "to_fifo", "FIFO"},
      {dir / "to_null", "character device"}, {dir / "sock", "socket"}, {"/proc/self/fd/0", ""}};
  for (const auto& [node, kind] : nodes) {
    struct stat st {};
    if (::stat(node.c_str(), &st) != 0 || S_ISREG(st.st_mode)) {
      continue;  // stdin is a regular file under some runners
    }
    for (const Overwrite policy : {Overwrite::kYes, Overwrite::kRefuse, Overwrite::kNever}) {
      try {
        OutputFile f(node, policy);
        ADD_FAILURE() << node << " accepted";
      } catch (const OutputRefused& e) {
        const std::string m = e.what();
        EXPECT_TRUE(contains(m, kind) && contains(m, "not a regular file") &&
                    !contains(m, "give -y"))
            << m;
      } catch (const OutputError& e) {
        ADD_FAILURE() << node << ": " << e.what();  // /dev and /proc are not writable folders
      }
    }
  }
  struct stat st {};
  ASSERT_EQ(::lstat((dir / "fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  ASSERT_EQ(::lstat((dir / "to_null").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  // A FIFO put in place during the run is not replaced at commit.
  {
    OutputFile f(dir / "late", Overwrite::kYes);
    f.write_all("x", 1);
    ASSERT_EQ(::mkfifo((dir / "late").c_str(), 0600), 0);
    EXPECT_THROW(f.commit(), OutputRefused);
  }
  ASSERT_EQ(::lstat((dir / "late").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_EQ(hidden_files(dir.path()), 0);
  ::close(sock);
}

TEST(OutputFile, ErrorsNameTheFileAndTheCause) {
  Scratch dir;
  auto create = [](const fs::path& p) {
    return error_of([&] { OutputFile f(p, Overwrite::kYes); });
  };
  EXPECT_TRUE(contains(create(dir / "no" / "x.csv"), "no such folder")) << create(dir / "no/x.csv");
  fs::create_directories(dir / "d.csv");
  EXPECT_TRUE(contains(create(dir / "d.csv"), "is a folder"));
  EXPECT_TRUE(contains(create(dir / "d.csv/"), "expected a file name"));
  // A name longer than the folder allows is blamed on the user's name, with the limit.
  const std::string long_name(300, 'a');
  const std::string m = create(dir / long_name);
  EXPECT_TRUE(contains(m, "file name too long (300 bytes") && contains(m, "allows 255")) << m;
  // A name that fits while the temporary's would not: the temporary is shortened, the file made.
  const std::string just_fits = std::string(250, 'b') + ".csv";
  write_file_safely(dir / just_fits, "ok", Overwrite::kRefuse);
  EXPECT_EQ(slurp(dir / just_fits), "ok");
  // A folder nobody may write: a read-only tmpfs (the only such folder root meets).
  Scratch ro;
  if (ro.mount_tmpfs("size=64k", MS_RDONLY)) {
    const std::string r = create(ro / "x.csv");
    EXPECT_TRUE(contains(r, "x.csv") && contains(r, "Read-only file system")) << r;
  }
  if (::geteuid() != 0) {
    fs::create_directories(dir / "denied");
    fs::permissions(dir / "denied", fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_TRUE(contains(create(dir / "denied/x.csv"), "Permission denied"));
    fs::permissions(dir / "denied", fs::perms::owner_all);
  }
  EXPECT_EQ(hidden_files(dir.path()), 0);
}

ssize_t disk_full(int, const void*, std::size_t) {
  errno = ENOSPC;
  return -1;
}

// A full disk: the old file stays whole, the message carries the errno text, no temporary is
// left. Injected through the write function, and for real on a 64 KiB tmpfs where one can be
// mounted.
TEST(OutputFile, FullDiskKeepsTheOldFileWhole) {
  Scratch dir;
  put(dir / "old.json", "the old output");
  {
    OutputFile f(dir / "old.json", Overwrite::kYes, &disk_full);
    const std::string m = error_of([&] { f.write_all("{}", 2); });
    EXPECT_TRUE(contains(m, "old.json") && contains(m, "No space left on device") &&
                contains(m, "the existing file is unchanged"))
        << m;
    EXPECT_EQ(hidden_files(dir.path()), 0);
  }
  EXPECT_EQ(slurp(dir / "old.json"), "the old output");
  Scratch small;
  if (!small.mount_tmpfs("size=64k")) {
    GTEST_SKIP() << "cannot mount a tmpfs here (needs CAP_SYS_ADMIN); the injected case passed";
  }
  put(small / "old.json", std::string(16 * 1024, 'o'));
  const std::string m = error_of([&] {
    write_file_safely(small / "old.json", std::string(256 * 1024, 'n'), Overwrite::kYes);
  });
  EXPECT_TRUE(contains(m, "No space left on device")) << m;
  EXPECT_EQ(slurp(small / "old.json"), std::string(16 * 1024, 'o'));
  EXPECT_EQ(hidden_files(small.path()), 0);
}

// Every signal that would end the process removes the temporary file (checked in a child), SIGPIPE
// from a closed pipe (`dvs_x | head`) included.
TEST(OutputFile, FatalSignalsRemoveTheTemporaryFile) {
  Scratch dir;
  for (int sig : {SIGTERM, SIGINT, SIGHUP, SIGQUIT, SIGPIPE, SIGABRT, SIGUSR1, SIGALRM}) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      OutputFile f(dir / "out.csv", Overwrite::kYes);
      f.write_all("partial", 7);
      if (sig == SIGPIPE) {
        int p[2];
        if (::pipe(p) == 0) {
          ::close(p[0]);
          [[maybe_unused]] const ssize_t n = ::write(p[1], "x", 1);  // the reader is gone
        }
      } else {
        ::raise(sig);
      }
      ::_exit(0);  // not reached
    }
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig)
        << "signal " << sig << ": " << status;
    EXPECT_FALSE(fs::exists(dir / "out.csv"));
    EXPECT_EQ(hidden_files(dir.path()), 0) << "signal " << sig;
  }
}

// SIGKILL cannot be caught: the next OutputFile in the folder removes the temporaries whose owner
// is dead, and keeps those of running processes and every other file.
TEST(OutputFile, TheNextRunRemovesTemporariesOfDeadOwners) {
  Scratch dir;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    OutputFile f(dir / "model.dvsw", Overwrite::kYes);
    f.write_all("half a model", 12);
    ::raise(SIGKILL);
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  ASSERT_EQ(hidden_files(dir.path()), 1);                 // the killed run's temporary
  const std::string live = ".model.dvs-1-abcdefgh.dvsw";  // pid 1 always runs
  const std::vector<std::string> kept{live,
                                      "w.dvsw.tmp",
                                      "w.dvsw.ckpt.tmp",
                                      ".x.dvs-12-short.csv",
                                      ".dvs-99999999-abcdefgh",
                                      ".notes.dvs-99999999-abcdefghi"};
  for (const std::string& name : kept)
    put(dir / name, "keep");
  write_file_safely(dir / "other.csv", "new", Overwrite::kRefuse);
  for (const std::string& name : kept)
    EXPECT_EQ(slurp(dir / name), "keep") << name;
  int temporaries = 0;
  for (const auto& e : fs::directory_iterator(dir.path()))
    temporaries += contains(e.path().filename().string(), ".dvs-" + std::to_string(pid) + "-");
  EXPECT_EQ(temporaries, 0);
  EXPECT_EQ(remove_dead_temporaries(dir.path()), 0);
  // A dead owner's name written by hand is removed too; the count says so.
  put(dir / ".a.dvs-99999999-abcdefgh.mp4", "old");
  EXPECT_EQ(remove_dead_temporaries(dir.path()), 1);
  EXPECT_FALSE(fs::exists(dir / ".a.dvs-99999999-abcdefgh.mp4"));
}

}  // namespace
}  // namespace dvs::core
