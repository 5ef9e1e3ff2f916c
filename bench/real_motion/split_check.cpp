#include "split_check.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace dvs::bench_rm {

std::string recording_of(const std::string& folder) {
  const std::string file = (std::filesystem::path(folder) / "synth.json").string();
  std::ifstream in(file);
  if (!in) {
    throw std::runtime_error(file + ": cannot be read (every clip must be a dvs_synth folder)");
  }
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    throw std::runtime_error(file + ": not a JSON object");
  }
  if (!j.contains("profile") || !j["profile"].is_string()) {
    throw std::runtime_error(file + ": no \"profile\" string");
  }
  const std::string profile = j["profile"].get<std::string>();
  const std::string log_prefix = "gyro-log:";
  if (profile.rfind(log_prefix, 0) == 0) {
    // The same log cut, re-noised or over another scene is still that recording.
    std::filesystem::path log(profile.substr(log_prefix.size()));
    if (log.filename().empty()) {
      log = log.parent_path();  // a folder given with a trailing slash
    }
    return "log:" + log.stem().string();
  }
  if (!j.contains("seed") || !j["seed"].is_number_integer()) {
    throw std::runtime_error(file + ": profile \"" + profile + "\" without an integer \"seed\"");
  }
  const std::string rotation = profile == "parallax" ? "walking" : profile;
  return "profile:" + rotation + ":" + std::to_string(j["seed"].get<long long>());
}

void check_split(const std::vector<SplitClip>& clips) {
  std::map<std::string, const SplitClip*> first_in_train, first_in_val;
  for (const SplitClip& c : clips) {
    if (c.split != "train" && c.split != "val") {
      throw std::invalid_argument(c.folder + ": split must be train or val, got '" + c.split + "'");
    }
    const std::string rec = recording_of(c.folder);
    auto& same = c.split == "train" ? first_in_train : first_in_val;
    const auto& other = c.split == "train" ? first_in_val : first_in_train;
    same.emplace(rec, &c);
    if (const auto it = other.find(rec); it != other.end()) {
      throw std::invalid_argument("wrong split: " + c.folder + " (" + c.split + ") and " +
                                  it->second->folder + " (" + it->second->split +
                                  ") are the same recording, " + rec +
                                  "; a recording belongs to one split only");
    }
  }
}

}  // namespace dvs::bench_rm
