#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

// Where a tool finds its weight file when the user names none. The path is never compiled in
// alone: a tool that is moved, installed or run from the build tree finds the same file, and when
// none is found the caller can say every place it looked.
namespace dvs::core::model {

// The places to look, in the order they are tried. Empty members are skipped.
struct WeightsSearch {
  std::filesystem::path explicit_file;   // --weights FILE: used as given, never a fallback
  std::optional<std::string> env_value;  // DVS_WEIGHTS: a file, or a folder searched as below
  std::filesystem::path executable_dir;  // the running program's folder
  std::filesystem::path installed_dir;   // <prefix>/share/dvs as configured at build time
  std::filesystem::path source_dir;      // the source tree's weights/ (build-tree runs only)
};

struct WeightsLookup {
  std::filesystem::path found;     // empty when nothing was found
  std::string origin;              // how it was found: "--weights", "DVS_WEIGHTS", a folder's role
  std::vector<std::string> tried;  // "PATH (role): why not", one per place looked in
};

// The weight file of a folder: dvs_default.dvsw, else default.dvsw, else the only *.dvsw in it.
// Empty (with `why` set) when the folder is missing, holds none, or holds several unnamed ones.
std::filesystem::path weights_in_folder(const std::filesystem::path& dir, std::string* why);

// Tries, in order: explicit_file; env_value (a file, or a folder); executable_dir/../share/dvs;
// executable_dir; installed_dir; source_dir. Folders met twice (an installed program sits in
// <prefix>/bin) are tried once. Throws std::runtime_error when explicit_file or env_value names
// something that is not there: a request the user made is never silently replaced.
WeightsLookup search_weights(const WeightsSearch& search);

// The folder of the running executable: /proc/self/exe where the system has it, else argv0
// made absolute (empty when argv0 is a bare name).
std::filesystem::path executable_dir(const char* argv0);

// search_weights with DVS_WEIGHTS from the environment, the executable's folder, the installed
// share/dvs and, when the executable lives in this project's build tree, the source weights/.
WeightsLookup find_default_weights(const char* argv0,
                                   const std::filesystem::path& explicit_file = {});

// "no weight file found; looked in:\n  PATH (role): why\n..." for an error message.
std::string describe_search(const WeightsLookup& lookup);

}  // namespace dvs::core::model
