#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "dvs/video/video_probe.hpp"

// Never lose a file: every file dvs writes goes to a new, uniquely named temporary file in the
// target's folder (created with O_EXCL), every write is checked, and it replaces the target only
// once complete (fsync, close, rename). On an error, a destructor, SIGINT or SIGTERM the temporary
// file is removed and the old target is left as it was.
namespace dvs::video {

// What happens when the target exists already (ffmpeg's -y / -n).
enum class Overwrite {
  kRefuse,  // an existing target is an error that names -y (the default of dvs_run)
  kYes,     // replace it (-y, --overwrite)
  kNever,   // never replace it (-n): also an error
};

// An output that would replace an input, another output or an existing file: refused before any
// work is done (dvs_run exits 2).
class OutputRefused : public VideoError {
 public:
  using VideoError::VideoError;
};

struct NamedPath {
  std::string role;  // "input video", "--path-csv", ...
  std::filesystem::path path;
};

// Throws OutputRefused when an output is the same file as an input or as another output: the same
// device and inode for files that exist (after following links), the same absolute, normalized
// path for those that do not exist yet. Empty paths are ignored.
void check_distinct_files(const std::vector<NamedPath>& inputs,
                          const std::vector<NamedPath>& outputs);

// Checks, without creating anything, that `target` could be written: its folder exists and is
// a writable folder, the target is not a folder, and `policy` allows replacing it when it exists.
// Throws OutputRefused (exists) or VideoError (the other causes), naming the path.
void check_output_target(const std::filesystem::path& target, Overwrite policy);

// A file being written under a temporary name beside `target`.
class OutputFile {
 public:
  // Runs check_output_target, then creates ".<name>.dvs-XXXXXX<ext>" in the target's folder with
  // O_CREAT | O_EXCL (a name no other run can share).
  OutputFile(const std::filesystem::path& target, Overwrite policy);
  ~OutputFile();  // removes the temporary file unless commit() succeeded
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  int fd() const { return fd_; }
  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temporary_path() const { return temp_; }

  // Writes all of `data` at the current offset; throws VideoError naming the target and the cause
  // (for example "No space left on device").
  void write_all(const void* data, std::size_t size);
  // Flushes to disk, closes and renames onto the target (without replacing a target that appeared
  // meanwhile unless the policy is kYes). Throws VideoError on any failure; the temporary file is
  // then removed and the old target is untouched.
  void commit();
  // Removes the temporary file now (idempotent).
  void discard();
  bool committed() const { return committed_; }

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  Overwrite policy_;
  int fd_ = -1;
  int slot_ = -1;  // signal-cleanup registry slot
  bool committed_ = false;
};

// Writes `bytes` to `target` through an OutputFile (temporary name, checked, renamed).
void write_file_safely(const std::filesystem::path& target, const std::string& bytes,
                       Overwrite policy);

}  // namespace dvs::video
