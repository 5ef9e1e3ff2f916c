#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

// Bounded reads: every file dvs reads whole (weights here; configs, lens profiles in the layers
// above) is checked before a byte of its body is read: it must be a regular file (not a device,
// FIFO or folder: /dev/zero never ends) no larger than the limit of its kind, and a format with a
// magic number has it checked first, so a 3 GB file of anything else costs a 4-byte read. Formats
// sniffed by their first line read at most a fixed prefix. In the engine, the lowest library,
// so that its weight reader and every reader above share the one helper.
namespace dvs::engine::io {

// The kind of file and its limits, for the checks and their messages.
struct ReadLimit {
  std::string_view kind;        // "--config file", "lens profile", ...
  std::uintmax_t max_bytes;     // the largest file of this kind that is accepted
  std::string_view magic = {};  // the bytes a file of this kind starts with, when it has any
};

// Each reader states the limit of its kind beside its format (weights_file.hpp's kWeightFileLimit):
// far above any real file, far below what would exhaust memory.

// Sniffing a format: no first line longer than this is looked at.
inline constexpr std::size_t kSniffBytes = 4096;

// A file refused before or while it was read: the message names the file, the kind and the
// limit or the cause (errno text).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws InputError unless `path` is a regular file (links followed) of at most limit.max_bytes
// bytes. Returns its size.
std::uintmax_t check_input_file(const std::filesystem::path& path, const ReadLimit& limit);

// The whole of `path` after check_input_file and the magic number check; a file that grows past
// its limit while it is read is refused too.
std::string read_file_bounded(const std::filesystem::path& path, const ReadLimit& limit);

// At most `max_bytes` from the start of `path`, whatever it is (a FIFO or device included, read
// once); empty when it cannot be opened. For format sniffing.
std::string read_prefix(const std::filesystem::path& path, std::size_t max_bytes = kSniffBytes);

}  // namespace dvs::engine::io
