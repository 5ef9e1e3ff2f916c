#pragma once

#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

// Never lose a file. Every file dvs writes, in every tool (videos, CSVs, JSON, plots, weights,
// checkpoints, calibrations, match files), goes through this module:
//  - an output may not be an input, a file the run reads (weights, sensor logs, calibration,
//    lens, config) or another output: check_distinct_files, before any work;
//  - an output must be a regular file or absent: a device, FIFO, socket or a link to one is
//    refused whatever the policy (-y included), since renaming over it would replace the node;
//  - an existing output is replaced only with -y (Overwrite::kYes), never with -n;
//  - the bytes go to a new temporary file beside the target, ".<stem>.dvs-<pid>-<random><ext>",
//    created with O_EXCL (no other run or user file can share it), every write checked, then
//    fsync, close and rename onto the target: the old target stays whole until the new one is;
//  - on an error, a destructor or any catchable signal that would end the process (SIGINT,
//    SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGABRT, SIGSEGV, ...) the temporary file is removed;
//  - every message names the file and carries the system's errno text.
// SIGKILL cannot be caught: its temporary file stays. The owner's pid is in the name, so the next
// OutputFile created in that folder removes the temporaries whose owner no longer runs (same user,
// regular file, pid gone). A run in another pid namespace or on another machine sharing the
// folder looks dead too; its commit then fails with an error and its old target is kept.
namespace dvs::core {

// What happens when the target exists already (ffmpeg's -y / -n).
enum class Overwrite {
  kRefuse,  // an existing target is an error that names -y (the tools' default)
  kYes,     // replace it (-y, --overwrite)
  kNever,   // never replace it (-n): also an error
};

// Any failure to write an output: the message names the file and the cause.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An output refused before any work (it is an input or another output, it exists without -y, it
// is not a regular file): tools exit 2.
class OutputRefused : public OutputError {
 public:
  using OutputError::OutputError;
};

struct NamedPath {
  std::string role;  // "input video", "--path-csv output", ...
  std::filesystem::path path;
};

// Throws OutputRefused when an output is the same file as an input or as another output: the same
// device and inode for files that exist (after following links), the same absolute, normalized
// path for those that do not exist yet. Empty paths are ignored.
void check_distinct_files(const std::vector<NamedPath>& inputs,
                          const std::vector<NamedPath>& outputs);

// Checks, without creating anything, that `target` could be written: its folder exists and is a
// writable folder, the name fits the folder's limit, the target is absent or a regular file (or a
// link to one), and `policy` allows replacing it when it exists. Throws OutputRefused (exists, not
// a regular file) or OutputError (the other causes), naming the path.
void check_output_target(const std::filesystem::path& target, Overwrite policy);

// Removes, in `folder`, the temporary files OutputFile left behind in runs that were killed
// (SIGKILL, power loss): names ".<anything>.dvs-<pid>-<8 letters or digits>[<ext>]", owned by
// this user, regular files, whose pid is not a running process. Returns how many were removed.
int remove_dead_temporaries(const std::filesystem::path& folder);

// The write(2) an OutputFile calls; tests inject failures (ENOSPC) through it.
using WriteFunction = ssize_t (*)(int fd, const void* data, std::size_t size);

// A file being written under a temporary name beside `target`.
class OutputFile {
 public:
  // Runs check_output_target, removes dead temporaries in the folder, then creates the temporary
  // file with O_CREAT | O_EXCL. Its stem is shortened where needed so that the name fits the
  // folder's limit as the target's does.
  OutputFile(const std::filesystem::path& target, Overwrite policy, WriteFunction write = nullptr);
  ~OutputFile();  // removes the temporary file unless commit() succeeded
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  int fd() const { return fd_; }
  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temporary_path() const { return temp_; }

  // Writes all of `data` at the current offset; throws OutputError naming the target and the cause
  // (for example "No space left on device"), after which the temporary file is removed.
  void write_all(const void* data, std::size_t size);
  // Flushes to disk, closes and renames onto the target (without replacing a target that appeared
  // meanwhile unless the policy is kYes, and never replacing one that became a device or FIFO).
  // Throws OutputError on any failure; the temporary file is then removed and the old target is
  // untouched.
  void commit();
  // Removes the temporary file now (idempotent).
  void discard();
  bool committed() const { return committed_; }

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  Overwrite policy_;
  WriteFunction write_;
  int fd_ = -1;
  int slot_ = -1;  // signal-cleanup registry slot
  bool committed_ = false;
};

// Writes `bytes` to `target` through an OutputFile (temporary name, checked, renamed).
void write_file_safely(const std::filesystem::path& target, const std::string& bytes,
                       Overwrite policy);

// The system's text for an errno value ("No space left on device").
std::string errno_text(int err);

}  // namespace dvs::core
