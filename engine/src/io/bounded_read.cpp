#include "dvs/engine/io/bounded_read.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

namespace dvs::engine::io {

namespace fs = std::filesystem;

namespace {

std::string errno_text(int err) {
  return std::error_code(err, std::generic_category()).message();
}

std::string node_kind(mode_t mode) {
  if (S_ISDIR(mode)) {
    return "a folder";
  }
  if (S_ISCHR(mode)) {
    return "a character device";
  }
  if (S_ISBLK(mode)) {
    return "a block device";
  }
  if (S_ISFIFO(mode)) {
    return "a FIFO (named pipe)";
  }
  if (S_ISSOCK(mode)) {
    return "a socket";
  }
  return "not a regular file";
}

std::string prefix(const fs::path& path, const ReadLimit& limit) {
  return path.string() + " (" + std::string(limit.kind) + "): ";
}

// Closes the descriptor on every path out.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) {
      ::close(fd);
    }
  }
};

// Reads up to `size` bytes at the current offset; returns how many (fewer only at the end).
std::size_t read_some(int fd, char* out, std::size_t size, const fs::path& path,
                      const ReadLimit& limit) {
  std::size_t got = 0;
  while (got < size) {
    const ssize_t n = ::read(fd, out + got, size - got);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      throw InputError(prefix(path, limit) + "read failed (" + errno_text(errno) + ")");
    }
    if (n == 0) {
      break;
    }
    got += static_cast<std::size_t>(n);
  }
  return got;
}

std::string shown_bytes(std::uintmax_t n) {
  if (n >= (1u << 20) && n % (1u << 20) == 0) {
    return std::to_string(n >> 20) + " MiB";
  }
  return std::to_string(n) + " bytes";
}

void check_stat(const struct stat& st, const fs::path& path, const ReadLimit& limit) {
  if (!S_ISREG(st.st_mode)) {
    throw InputError(prefix(path, limit) + "is " + node_kind(st.st_mode) +
                     ", expected a regular file");
  }
  if (static_cast<std::uintmax_t>(st.st_size) > limit.max_bytes) {
    throw InputError(prefix(path, limit) + std::to_string(st.st_size) + " bytes, more than the " +
                     shown_bytes(limit.max_bytes) + " a " + std::string(limit.kind) +
                     " may have; nothing of it was read");
  }
}

}  // namespace

std::uintmax_t check_input_file(const fs::path& path, const ReadLimit& limit) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw InputError(prefix(path, limit) + "cannot open it (" + errno_text(errno) + ")");
  }
  check_stat(st, path, limit);
  return static_cast<std::uintmax_t>(st.st_size);
}

std::string read_file_bounded(const fs::path& path, const ReadLimit& limit) {
  // O_NONBLOCK: opening a FIFO without a writer must not hang; it is refused by fstat below.
  Fd f{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK)};
  if (f.fd < 0) {
    throw InputError(prefix(path, limit) + "cannot open it (" + errno_text(errno) + ")");
  }
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) {
    throw InputError(prefix(path, limit) + "cannot examine it (" + errno_text(errno) + ")");
  }
  check_stat(st, path, limit);  // the file opened, not whatever the name points to later
  const auto size = static_cast<std::size_t>(st.st_size);
  std::string bytes;
  if (!limit.magic.empty()) {
    std::string head(limit.magic.size(), '\0');
    head.resize(read_some(f.fd, head.data(), head.size(), path, limit));
    if (head != limit.magic) {
      throw InputError(prefix(path, limit) + "does not start with the magic number '" +
                       std::string(limit.magic) + "' of a " + std::string(limit.kind) +
                       "; the rest was not read");
    }
    bytes = std::move(head);
  }
  // One byte more than the size seen: a file that grew meanwhile is noticed, not read on.
  const std::size_t want = std::min<std::uintmax_t>(size, limit.max_bytes) + 1;
  const std::size_t have = bytes.size();
  bytes.resize(want > have ? want : have);
  bytes.resize(have + read_some(f.fd, bytes.data() + have, bytes.size() - have, path, limit));
  if (bytes.size() > size) {
    throw InputError(prefix(path, limit) + "grew while it was read (" + std::to_string(size) +
                     " bytes when opened); nothing of it was used");
  }
  return bytes;
}

std::string read_prefix(const fs::path& path, std::size_t max_bytes) {
  Fd f{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK)};
  if (f.fd < 0) {
    return {};
  }
  std::string bytes(max_bytes, '\0');
  std::size_t got = 0;
  while (got < max_bytes) {
    const ssize_t n = ::read(f.fd, bytes.data() + got, max_bytes - got);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n <= 0) {
      break;  // the end, an error, or a FIFO with nothing to read yet
    }
    got += static_cast<std::size_t>(n);
  }
  bytes.resize(got);
  return bytes;
}

}  // namespace dvs::engine::io
