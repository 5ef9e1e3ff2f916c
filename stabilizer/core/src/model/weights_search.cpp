#include "dvs/core/model/weights_search.hpp"

#include <cstdlib>
#include <stdexcept>
#include <system_error>

// DVS_INSTALLED_WEIGHTS_DIR, DVS_BUILD_TREE_DIR and DVS_SOURCE_WEIGHTS_DIR come from
// stabilizer/core/src/model/CMakeLists.txt, for this file only.
#ifndef DVS_INSTALLED_WEIGHTS_DIR
#define DVS_INSTALLED_WEIGHTS_DIR ""
#endif
#ifndef DVS_BUILD_TREE_DIR
#define DVS_BUILD_TREE_DIR ""
#endif
#ifndef DVS_SOURCE_WEIGHTS_DIR
#define DVS_SOURCE_WEIGHTS_DIR ""
#endif

namespace dvs::core::model {
namespace {

namespace fs = std::filesystem;

// A folder's identity for de-duplication: its canonical path when it exists, else its normal form.
fs::path identity(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal() : c;
}

bool is_inside(const fs::path& child, const fs::path& parent) {
  if (parent.empty())
    return false;
  const fs::path c = identity(child), p = identity(parent);
  auto ci = c.begin();
  for (auto pi = p.begin(); pi != p.end(); ++pi, ++ci) {
    if (pi->empty())  // a trailing separator
      continue;
    if (ci == c.end() || *ci != *pi)
      return false;
  }
  return true;
}

}  // namespace

fs::path weights_in_folder(const fs::path& dir, std::string* why) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    if (why)
      *why = fs::exists(dir, ec) ? "not a folder" : "no such folder";
    return {};
  }
  for (const char* name : {"dvs_default.dvsw", "default.dvsw"}) {
    if (fs::is_regular_file(dir / name, ec))
      return dir / name;
  }
  std::vector<fs::path> found;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::error_code fe;
    if (e.is_regular_file(fe) && e.path().extension() == ".dvsw")
      found.push_back(e.path());
  }
  if (found.size() == 1)
    return found.front();
  if (why) {
    *why = found.empty() ? "no .dvsw file"
                         : std::to_string(found.size()) +
                               " .dvsw files and none named dvs_default.dvsw: ambiguous";
  }
  return {};
}

WeightsLookup search_weights(const WeightsSearch& s) {
  WeightsLookup r;
  std::error_code ec;
  if (!s.explicit_file.empty()) {
    const fs::file_status st = fs::status(s.explicit_file, ec);
    if (!fs::is_regular_file(st)) {
      // Say what the path is: "no such file" for a folder or a FIFO sends the user looking
      // for a typo.
      const std::string what = !fs::exists(st)        ? "no such file"
                               : fs::is_directory(st) ? "is a folder, expected a .dvsw file"
                               : fs::is_fifo(st)      ? "is a FIFO (named pipe), expected a file"
                               : fs::is_socket(st)    ? "is a socket, expected a file"
                               : fs::is_character_file(st) || fs::is_block_file(st)
                                   ? "is a device, expected a file"
                                   : "is not a regular file";
      throw std::runtime_error("--weights " + s.explicit_file.string() + ": " + what);
    }
    r.found = s.explicit_file;
    r.origin = "--weights";
    return r;
  }
  if (s.env_value && !s.env_value->empty()) {
    const fs::path p = *s.env_value;
    if (fs::is_regular_file(p, ec)) {
      r.found = p;
      r.origin = "DVS_WEIGHTS";
      return r;
    }
    std::string why;
    r.found = weights_in_folder(p, &why);
    if (r.found.empty()) {
      throw std::runtime_error("DVS_WEIGHTS=" + p.string() +
                               ": neither a weight file nor a folder with one (" + why + ")");
    }
    r.origin = "DVS_WEIGHTS folder";
    return r;
  }
  r.tried.push_back("DVS_WEIGHTS (environment): not set");

  struct Place {
    fs::path dir;
    const char* role;
  };
  std::vector<Place> places;
  if (!s.executable_dir.empty()) {
    places.push_back({s.executable_dir / ".." / "share" / "dvs", "beside the executable"});
    places.push_back({s.executable_dir, "the executable's folder"});
  }
  places.push_back({s.installed_dir, "installed share/dvs"});
  places.push_back({s.source_dir, "source tree weights/"});
  std::vector<fs::path> seen;
  for (const Place& p : places) {
    if (p.dir.empty())
      continue;
    const fs::path id = identity(p.dir);
    bool dup = false;
    for (const auto& q : seen)
      dup = dup || q == id;
    if (dup)
      continue;
    seen.push_back(id);
    std::string why;
    const fs::path f = weights_in_folder(p.dir, &why);
    if (!f.empty()) {
      r.found = f.lexically_normal();
      r.origin = p.role;
      return r;
    }
    r.tried.push_back(p.dir.lexically_normal().string() + " (" + p.role + "): " + why);
  }
  return r;
}

fs::path executable_dir(const char* argv0) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && !self.empty())
    return self.parent_path();
  if (argv0 == nullptr)
    return {};
  const fs::path a = argv0;
  if (!a.has_parent_path())  // found through PATH: no folder to go on
    return {};
  return fs::absolute(a, ec).parent_path();
}

WeightsLookup find_default_weights(const char* argv0, const fs::path& explicit_file) {
  WeightsSearch s;
  s.explicit_file = explicit_file;
  if (const char* env = std::getenv("DVS_WEIGHTS"))
    s.env_value = std::string(env);
  s.executable_dir = executable_dir(argv0);
  s.installed_dir = DVS_INSTALLED_WEIGHTS_DIR;
  // The source tree's weights/ only for a program of this build tree: an installed or copied one
  // must not depend on (or be fooled by) a source checkout that happens to still exist.
  if (is_inside(s.executable_dir, DVS_BUILD_TREE_DIR))
    s.source_dir = DVS_SOURCE_WEIGHTS_DIR;
  return search_weights(s);
}

std::string describe_search(const WeightsLookup& lookup) {
  std::string out = "no weight file found; looked in:";
  for (const auto& t : lookup.tried)
    out += "\n  " + t;
  return out;
}

}  // namespace dvs::core::model
