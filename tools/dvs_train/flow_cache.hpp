#pragma once

#include <optional>
#include <string>
#include <vector>

// Binary caches of the network's flow input, so that epochs (and later runs) do not recompute or
// re-read flows. One file per (source, flow settings) key, named by the key's hash; the key is
// stored in the file and checked on reading, so a hash collision or a changed setting is a miss.
namespace dvs::train_tool {

std::string flow_cache_path(const std::string& dir, const std::string& key);
// The flows stored for `key`, or nothing (missing, other key, damaged: a miss, never an error).
std::optional<std::vector<std::vector<float>>> read_flow_cache(const std::string& path,
                                                               const std::string& key);
void write_flow_cache(const std::string& path, const std::string& key,
                      const std::vector<std::vector<float>>& flows);

}  // namespace dvs::train_tool
