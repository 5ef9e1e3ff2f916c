#pragma once

#include <optional>
#include <string>
#include <vector>

// Binary caches of the network's flow input, so that epochs (and later runs) do not recompute or
// re-read flows. One file per (source, flow settings) key, named by the key's hash; the key is
// stored in the file and checked on reading, so a hash collision or a changed setting is a miss.
// The key holds each input's identity (input_identity), so a changed input is a miss too, and
// the file ends with a checksum of everything before it: a damaged file, or one holding a NaN or
// an infinity, is refused and recomputed.
namespace dvs::core::training {

// What identifies an input file's content for the cache key: its path, size, modification time
// and a 64-bit FNV-1a hash of its first and last MiB (a file replaced by another of the same
// size and time is still told apart unless only its middle differs).
std::string input_identity(const std::string& path);

// The version of the computation that makes the network's flow input from an input: for a video,
// video::FlowFeatures (decoding, DIS, OIS removal, resampling to the network's size, scaling);
// for a paper folder, the .flo reading and resampling. Every key starts with it
// (flow_cache_key), so flows that an older build computed differently are a miss, not reused.
// Raise it with every change that alters those flows.
inline constexpr int kFlowInputVersion = 1;

// A cache key: "flowv<version>|" + what identifies the input and the settings.
std::string flow_cache_key(int flow_input_version, const std::string& what);

std::string flow_cache_path(const std::string& dir, const std::string& key);
// The flows stored for `key`, or nothing: a missing file or another key is a plain miss; a file
// that is truncated, fails its checksum or holds non-finite values is a miss too, with the cause
// in `*problem` (when given) so that the caller can say why it recomputes.
std::optional<std::vector<std::vector<float>>> read_flow_cache(const std::string& path,
                                                               const std::string& key,
                                                               std::string* problem = nullptr);
// Refuses non-finite flows (std::runtime_error): they would poison every later run.
void write_flow_cache(const std::string& path, const std::string& key,
                      const std::vector<std::vector<float>>& flows);

}  // namespace dvs::core::training
