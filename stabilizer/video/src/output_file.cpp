#include "dvs/video/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <mutex>
#include <optional>
#include <random>
#include <system_error>

namespace dvs::video {

namespace fs = std::filesystem;

namespace {

// Temporary files to remove when SIGINT / SIGTERM arrive. The handler only reads fixed buffers
// and calls unlink(), both async-signal-safe.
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

void install_handlers_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction old {};
      if (sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_DFL) {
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

std::string errno_text(int err) {
  return std::error_code(err, std::generic_category()).message();
}

fs::path folder_of(const fs::path& target) {
  const fs::path parent = target.parent_path();
  return parent.empty() ? fs::path(".") : parent;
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

}  // namespace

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
    throw VideoError("empty output file name");
  }
  const fs::path folder = folder_of(target);
  std::error_code ec;
  const fs::file_status fst = fs::status(folder, ec);
  if (!fs::exists(fst)) {
    throw VideoError(target.string() + ": no such folder: " + folder.string());
  }
  if (!fs::is_directory(fst)) {
    throw VideoError(target.string() + ": " + folder.string() + " is not a folder");
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    throw VideoError(target.string() + ": cannot create files in " + folder.string() + " (" +
                     errno_text(errno) + ")");
  }
  const fs::file_status tst = fs::status(target, ec);
  if (fs::is_directory(tst)) {
    throw VideoError(target.string() + ": is a folder, expected a file name");
  }
  if (fs::exists(tst) || fs::is_symlink(fs::symlink_status(target, ec))) {
    if (policy == Overwrite::kRefuse) {
      throw OutputRefused(target.string() +
                          ": exists already; give -y (--overwrite) to replace it");
    }
    if (policy == Overwrite::kNever) {
      throw OutputRefused(target.string() + ": exists already and -n never replaces a file");
    }
  }
}

OutputFile::OutputFile(const fs::path& target, Overwrite policy)
    : target_(target), policy_(policy) {
  check_output_target(target, policy);
  const fs::path folder = folder_of(target);
  std::random_device rd;
  std::mt19937_64 rng((static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^
                      static_cast<std::uint64_t>(::getpid()));
  static const char kChars[] = "abcdefghijklmnopqrstuvwxyz0123456789";
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string suffix;
    for (int i = 0; i < 8; ++i) {
      suffix += kChars[rng() % (sizeof kChars - 1)];
    }
    std::string name(1, '.');
    name.append(target.stem().string()).append(".dvs-").append(suffix);
    name.append(target.extension().string());
    const fs::path temp = folder / name;
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      fd_ = fd;
      temp_ = temp;
      slot_ = register_temporary(temp_);
      return;
    }
    if (errno != EEXIST) {
      throw VideoError(target.string() + ": cannot create a file in " + folder.string() + " (" +
                       errno_text(errno) + ")");
    }
  }
  throw VideoError(target.string() + ": no free temporary name in " + folder.string());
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
    throw VideoError(target_.string() + ": write after the file was closed");
  }
  const auto* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd_, p, size);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      throw VideoError(target_.string() + ": write failed (" + errno_text(errno) + ")");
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
    throw VideoError(target_.string() + ": commit of a discarded file");
  }
  const auto fail = [&](const std::string& what, int err) {
    discard();
    throw VideoError(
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

}  // namespace dvs::video
