#include "dvs/core/io/output_file.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <random>
#include <system_error>
#include <utility>

namespace dvs::core {

namespace fs = std::filesystem;

namespace {

// Temporary files to remove when a signal ends the process. The registry is process-wide because
// a signal handler can reach nothing else; the handler only reads fixed buffers and calls
// unlink(), signal() and raise(), all async-signal-safe.
constexpr int kSlots = 64;
constexpr std::size_t kPathMax = 4096;
struct Slot {
  std::atomic<int> used{0};
  char path[kPathMax] = {};
};
std::array<Slot, kSlots> g_slots;

extern "C" void remove_temporaries_and_die(int sig) {
  for (Slot& s : g_slots) {
    if (s.used.load() == 1) {
      ::unlink(s.path);
    }
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

// Every catchable signal whose default action ends the process.
constexpr int kFatalSignals[] = {
    SIGHUP,    SIGINT,  SIGQUIT, SIGILL,  SIGTRAP, SIGABRT, SIGBUS,    SIGFPE,  SIGUSR1, SIGSEGV,
    SIGUSR2,   SIGPIPE, SIGALRM, SIGTERM, SIGXCPU, SIGXFSZ, SIGVTALRM, SIGPROF, SIGSYS,
#ifdef SIGSTKFLT
    SIGSTKFLT,
#endif
#ifdef SIGPWR
    SIGPWR,
#endif
};

void install_handlers_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : kFatalSignals) {
      // A handler the program set (or SIG_IGN, e.g. SIGPIPE ignored by a caller) is kept.
      struct sigaction old {};
      if (sigaction(sig, nullptr, &old) == 0 && !(old.sa_flags & SA_SIGINFO) &&
          old.sa_handler == SIG_DFL) {
        struct sigaction sa {};
        sa.sa_handler = remove_temporaries_and_die;
        sigemptyset(&sa.sa_mask);
        sigaction(sig, &sa, nullptr);
      }
    }
  });
}

int register_temporary(const fs::path& p) {
  install_handlers_once();
  const std::string s = p.string();
  if (s.size() + 1 > kPathMax) {
    return -1;
  }
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_slots[i].used.compare_exchange_strong(expected, 2)) {  // 2: being filled
      std::memcpy(g_slots[i].path, s.c_str(), s.size() + 1);
      g_slots[i].used.store(1);
      return i;
    }
  }
  return -1;
}

void unregister_temporary(int slot) {
  if (slot >= 0) {
    g_slots[slot].used.store(0);
  }
}

fs::path folder_of(const fs::path& target) {
  const fs::path parent = target.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

std::size_t name_max(const fs::path& folder) {
  const long n = ::pathconf(folder.c_str(), _PC_NAME_MAX);
  return n > 0 ? static_cast<std::size_t>(n) : 255;
}

const char* node_kind(mode_t mode) {
  if (S_ISCHR(mode)) {
    return "character device";
  }
  if (S_ISBLK(mode)) {
    return "block device";
  }
  if (S_ISFIFO(mode)) {
    return "FIFO (named pipe)";
  }
  if (S_ISSOCK(mode)) {
    return "socket";
  }
  return "special file";
}

std::string link_text(const fs::path& p) {
  std::error_code ec;
  const fs::path to = fs::read_symlink(p, ec);
  return ec ? std::string() : " (a link to " + to.string() + ")";
}

struct Identity {
  bool exists = false;
  dev_t dev = 0;
  ino_t ino = 0;
  fs::path normal;  // absolute, normalized, links resolved where they exist
};

Identity identify(const fs::path& p) {
  Identity id;
  struct stat st {};
  if (::stat(p.c_str(), &st) == 0) {
    id.exists = true;
    id.dev = st.st_dev;
    id.ino = st.st_ino;
  }
  std::error_code ec;
  id.normal = fs::weakly_canonical(fs::absolute(p, ec), ec);
  if (ec) {
    id.normal = fs::absolute(p).lexically_normal();
  }
  return id;
}

bool same_file(const Identity& a, const Identity& b) {
  if (a.exists && b.exists) {
    return a.dev == b.dev && a.ino == b.ino;
  }
  return a.normal == b.normal;
}

// What stands at `target` now: nothing, a regular file (or a link to one, or a dangling link), or
// something an output must never replace (the message says what). Other lstat errors throw.
enum class TargetKind { kAbsent, kFile, kFolder, kSpecial };
TargetKind target_kind(const fs::path& target, std::string& what) {
  struct stat lst {};
  if (::lstat(target.c_str(), &lst) != 0) {
    if (errno == ENOENT) {
      return TargetKind::kAbsent;
    }
    throw OutputError(target.string() + ": cannot examine it (" + errno_text(errno) + ")");
  }
  struct stat st = lst;
  if (S_ISLNK(lst.st_mode)) {
    if (::stat(target.c_str(), &st) != 0) {
      if (errno == ENOENT) {
        return TargetKind::kFile;  // a dangling link: replaced like a file
      }
      throw OutputError(target.string() + ": cannot follow the link" + link_text(target) + " (" +
                        errno_text(errno) + ")");
    }
  }
  if (S_ISDIR(st.st_mode)) {
    return TargetKind::kFolder;
  }
  if (S_ISREG(st.st_mode)) {
    return TargetKind::kFile;
  }
  what = std::string(node_kind(st.st_mode)) + (S_ISLNK(lst.st_mode) ? link_text(target) : "");
  return TargetKind::kSpecial;
}

[[noreturn]] void refuse_special(const fs::path& target, const std::string& what) {
  throw OutputRefused(target.string() + ": is a " + what +
                      ", not a regular file; dvs writes only regular files and never replaces a "
                      "device, FIFO or socket (-y does not change that); nothing was done");
}

// ".<stem>.dvs-<pid>-<random><ext>", the stem (then the extension) shortened at a UTF-8 character
// boundary so that the name is no longer than the folder allows.
std::string temporary_name(const fs::path& target, const std::string& random, std::size_t limit) {
  std::string stem = target.stem().string();
  std::string ext = target.extension().string();
  const std::string tag = ".dvs-" + std::to_string(::getpid()) + "-" + random;
  const std::size_t fixed = 1 + tag.size();
  if (fixed + ext.size() > limit) {
    ext.clear();
  }
  const std::size_t room = limit > fixed + ext.size() ? limit - fixed - ext.size() : 0;
  if (stem.size() > room) {
    stem.resize(room);
    while (!stem.empty() && (static_cast<unsigned char>(stem.back()) & 0xC0) == 0x80) {
      stem.pop_back();  // a continuation byte: drop the partial character
    }
    if (!stem.empty() && (static_cast<unsigned char>(stem.back()) & 0xC0) == 0xC0) {
      stem.pop_back();  // the lead byte of the dropped character
    }
  }
  return "." + stem + tag + ext;
}

// The pid in a temporary file name made by temporary_name, or -1 when the name is not one.
long temporary_owner(const std::string& name) {
  if (name.empty() || name[0] != '.') {
    return -1;
  }
  const std::size_t at = name.rfind(".dvs-");
  if (at == std::string::npos || at == 0) {
    return -1;
  }
  std::size_t i = at + 5;
  long pid = 0;
  const std::size_t digits_begin = i;
  while (i < name.size() && name[i] >= '0' && name[i] <= '9' && i - digits_begin < 10) {
    pid = pid * 10 + (name[i] - '0');
    ++i;
  }
  if (i == digits_begin || i >= name.size() || name[i] != '-') {
    return -1;
  }
  ++i;
  for (int k = 0; k < 8; ++k, ++i) {
    if (i >= name.size() ||
        !((name[i] >= 'a' && name[i] <= 'z') || (name[i] >= '0' && name[i] <= '9'))) {
      return -1;
    }
  }
  if (i != name.size() && name[i] != '.') {
    return -1;
  }
  return pid > 0 ? pid : -1;
}

}  // namespace

std::string errno_text(int err) {
  return std::error_code(err, std::generic_category()).message();
}

void check_distinct_files(const std::vector<NamedPath>& inputs,
                          const std::vector<NamedPath>& outputs) {
  std::vector<std::pair<const NamedPath*, Identity>> ins, outs;
  for (const NamedPath& n : inputs) {
    if (!n.path.empty()) {
      ins.emplace_back(&n, identify(n.path));
    }
  }
  for (const NamedPath& n : outputs) {
    if (n.path.empty()) {
      continue;
    }
    const Identity id = identify(n.path);
    for (const auto& [in, in_id] : ins) {
      if (same_file(id, in_id)) {
        throw OutputRefused("refusing to write " + n.role + " " + n.path.string() + ": it is the " +
                            in->role + " (" + in->path.string() + "); nothing was done");
      }
    }
    for (const auto& [other, other_id] : outs) {
      if (same_file(id, other_id)) {
        throw OutputRefused("refusing to write " + n.role + " " + n.path.string() +
                            ": it is the same file as " + other->role + " (" +
                            other->path.string() + "); nothing was done");
      }
    }
    outs.emplace_back(&n, id);
  }
}

void check_output_target(const fs::path& target, Overwrite policy) {
  if (target.empty()) {
    throw OutputError("empty output file name");
  }
  const std::string name = target.filename().string();
  if (name.empty() || name == "." || name == "..") {
    throw OutputError(target.string() + ": names a folder, expected a file name");
  }
  const fs::path folder = folder_of(target);
  struct stat fst {};
  if (::stat(folder.c_str(), &fst) != 0) {
    if (errno == ENOENT) {
      throw OutputError(target.string() + ": no such folder: " + folder.string());
    }
    throw OutputError(target.string() + ": cannot reach the folder " + folder.string() + " (" +
                      errno_text(errno) + ")");
  }
  if (!S_ISDIR(fst.st_mode)) {
    throw OutputError(target.string() + ": " + folder.string() + " is not a folder");
  }
  const std::size_t limit = name_max(folder);
  if (name.size() > limit) {
    throw OutputError(target.string() + ": file name too long (" + std::to_string(name.size()) +
                      " bytes; " + folder.string() + " allows " + std::to_string(limit) + ")");
  }
  // What the target is comes before whether the folder is writable: a device is refused as such.
  std::string what;
  const TargetKind kind = target_kind(target, what);
  if (kind == TargetKind::kFolder) {
    throw OutputError(target.string() + ": is a folder, expected a file name");
  }
  if (kind == TargetKind::kSpecial) {
    refuse_special(target, what);
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    throw OutputError(target.string() + ": cannot create files in " + folder.string() + " (" +
                      errno_text(errno) + ")");
  }
  if (kind == TargetKind::kAbsent) {
    return;
  }
  if (policy == Overwrite::kRefuse) {
    throw OutputRefused(target.string() + ": exists already; give -y (--overwrite) to replace it");
  }
  if (policy == Overwrite::kNever) {
    throw OutputRefused(target.string() + ": exists already and -n never replaces a file");
  }
}

int remove_dead_temporaries(const fs::path& folder) {
  DIR* dir = ::opendir(folder.c_str());
  if (!dir) {
    return 0;
  }
  int removed = 0;
  const pid_t self = ::getpid();
  while (const dirent* e = ::readdir(dir)) {
    const std::string name = e->d_name;
    const long pid = temporary_owner(name);
    if (pid <= 0 || pid == self) {
      continue;
    }
    struct stat st {};
    if (::fstatat(::dirfd(dir), e->d_name, &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode) ||
        st.st_uid != ::geteuid()) {
      continue;
    }
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) {
      continue;  // running (or someone else's process)
    }
    if (::unlinkat(::dirfd(dir), e->d_name, 0) == 0) {
      ++removed;
    }
  }
  ::closedir(dir);
  return removed;
}

OutputFile::OutputFile(const fs::path& target, Overwrite policy, WriteFunction write)
    : target_(target), policy_(policy), write_(write ? write : &::write) {
  check_output_target(target, policy);
  const fs::path folder = folder_of(target);
  remove_dead_temporaries(folder);
  const std::size_t limit = name_max(folder);
  std::random_device rd;
  std::mt19937_64 rng((static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^
                      static_cast<std::uint64_t>(::getpid()));
  static const char kChars[] = "abcdefghijklmnopqrstuvwxyz0123456789";
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string suffix;
    for (int i = 0; i < 8; ++i) {
      suffix += kChars[rng() % (sizeof kChars - 1)];
    }
    const fs::path temp = folder / temporary_name(target, suffix, limit);
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      fd_ = fd;
      temp_ = temp;
      slot_ = register_temporary(temp_);
      return;
    }
    const int err = errno;
    if (err == ENAMETOOLONG) {
      throw OutputError(target.string() + ": the temporary file's path " + temp.string() + " (" +
                        std::to_string(temp.string().size()) +
                        " bytes) is too long for the system (" + errno_text(err) +
                        "); give a shorter folder path");
    }
    if (err != EEXIST) {
      throw OutputError(target.string() + ": cannot create the temporary file " + temp.string() +
                        " (" + errno_text(err) + ")");
    }
  }
  throw OutputError(target.string() + ": no free temporary name in " + folder.string());
}

OutputFile::~OutputFile() {
  discard();
}

void OutputFile::discard() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (!committed_ && !temp_.empty()) {
    ::unlink(temp_.c_str());
  }
  unregister_temporary(slot_);
  slot_ = -1;
  temp_.clear();
}

void OutputFile::write_all(const void* data, std::size_t size) {
  if (fd_ < 0) {
    throw OutputError(target_.string() + ": write after the file was closed");
  }
  const auto* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = write_(fd_, p, size);
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) {
        continue;
      }
      discard();
      throw OutputError(
          target_.string() + ": write failed (" + errno_text(err) + "); " +
          (fs::exists(target_) ? "the existing file is unchanged" : "nothing was written"));
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
}

void OutputFile::commit() {
  if (committed_) {
    return;
  }
  if (fd_ < 0) {
    throw OutputError(target_.string() + ": commit of a discarded file");
  }
  const auto fail = [&](const std::string& what, int err) {
    discard();
    throw OutputError(
        target_.string() + ": " + what + " (" + errno_text(err) + "); " +
        (fs::exists(target_) ? "the existing file is unchanged" : "nothing was written"));
  };
  if (::fsync(fd_) != 0 && errno != EINVAL && errno != EROFS) {
    fail("flushing to disk failed", errno);
  }
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    fail("closing failed", errno);
  }
  // A device or FIFO put there during the run is never replaced.
  std::string what;
  if (target_kind(target_, what) == TargetKind::kSpecial) {
    discard();
    refuse_special(target_, what);
  }
  if (policy_ == Overwrite::kYes) {
    if (::rename(temp_.c_str(), target_.c_str()) != 0) {
      fail("cannot rename " + temp_.string() + " onto it", errno);
    }
  } else {
    // link() never replaces: a target that appeared during the run is kept.
    if (::link(temp_.c_str(), target_.c_str()) == 0) {
      ::unlink(temp_.c_str());
    } else if (errno == EEXIST) {
      discard();
      throw OutputRefused(target_.string() +
                          ": appeared while dvs was writing it and is kept; give -y to replace it");
    } else {
      // Folders without hard links (some FUSE / network mounts): check, then rename.
      struct stat st {};
      if (::lstat(target_.c_str(), &st) == 0) {
        discard();
        throw OutputRefused(target_.string() + ": appeared while dvs was writing it and is kept");
      }
      if (::rename(temp_.c_str(), target_.c_str()) != 0) {
        fail("cannot rename " + temp_.string() + " onto it", errno);
      }
    }
  }
  committed_ = true;
  unregister_temporary(slot_);
  slot_ = -1;
}

void write_file_safely(const fs::path& target, const std::string& bytes, Overwrite policy) {
  OutputFile f(target, policy);
  f.write_all(bytes.data(), bytes.size());
  f.commit();
}

}  // namespace dvs::core
