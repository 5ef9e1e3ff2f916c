#pragma once

#include <string>
#include <vector>

// The harness's split rule (issue 30): a recording is in one split only. Every clip of
// render_clips.sh is a dvs_synth folder whose synth.json says what moved its camera: a real gyro
// log ("gyro-log:PATH", the recording is the log, whatever the scene or noise seed) or a
// parametric profile with its seed (parallax draws walking's rotation for the same seed, so
// parallax_N and walking_N are one recording).
namespace dvs::bench_rm {

struct SplitClip {
  std::string split;   // train | val
  std::string folder;  // the dvs_synth clip folder (holds synth.json)
};

// "log:STEM" or "profile:NAME:SEED" from FOLDER/synth.json. Throws std::runtime_error naming the
// file when it is missing, not JSON, or lacks "profile" (or "seed" for a profile).
std::string recording_of(const std::string& folder);

// Throws std::invalid_argument naming both clips and the recording when one recording is in
// both splits (a val clip made from a train recording).
void check_split(const std::vector<SplitClip>& clips);

}  // namespace dvs::bench_rm
