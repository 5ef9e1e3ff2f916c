#include "options.hpp"

#include "dvs/core/sensors/axis_map.hpp"
#include "dvs/tools/cli.hpp"

namespace dvs::sync_tool {
namespace {

constexpr const char* kHelp =
    R"(dvs_sync - estimate a recording's gyro-to-video clock offset, rolling-shutter readout,
gyro axis map (and, on request, focal length) from KLT features tracked between consecutive
frames, and write them as a calibration file that dvs_run, dvs_train and dvs_eval read.

usage: dvs_sync INPUT [options]

INPUT is what dvs_run takes: a video (its log beside it), a .gcsv or dvs sensor file with the
video beside it, or a recording folder (paper layout; phone capture with frames/). Existing
calibration files are ignored: the fit starts from the log as it is.

  --sensors PATH       the sensor log, when it is not found beside INPUT
  --first N --last M   frames to track (indices into the recording; default 0 .. 150)
  --shifts A:B         image sequences: file N <-> 0-based frame-log row N+s, s in A..B (-2:2)
  --offset-range-ms R  coarse offset search within +-R ms (200)
  --step-ms S          coarse step (1)
  --readout-ms T       readout to start from / to use (default: the log's, else 20)
  --fixed-readout      do not estimate the readout
  --axes WHICH         proper (the 24 rotations, default), all (also the 24 reflections: one
                       winning means a sign convention is wrong) or a Gyroflow orientation
                       string (fixed), e.g. XYZ
  --estimate-focal     fit the focal length too (needs rotation in the clip; panning is best)
  --focal PX           the focal length to start from (default: the log's, else width / 1.27)
  --camera-fov-deg D   alternatively: the camera's horizontal field of view
  --lens FILE          the camera's lens (a Gyroflow lens profile, scaled to the video): tracked
                       points are undistorted through it before the fit (not with
                       --estimate-focal)
  --trim F             fraction of smallest residuals in the cost (0.9)
  --huber PX           Huber threshold in px (2)
  --max-corners N      corners per frame (300)
  --matches-in FILE    read correspondences (dvs-matches,1) instead of tracking
  --matches-out FILE   write the tracked correspondences
  -w, --write-calibration [FILE]
                       write the result (default: STEM.calib.txt beside the video or log, or
                       dvs.calib.txt in a recording folder)
  -y, --overwrite      replace outputs that exist (default: refuse, exit status 2)
  -n                   never replace an existing file (exit status 2 when one exists)
No output may be an input or a file the recording is read from (refused with exit status 2,
-y or not); each is written under a temporary name and renamed when complete.

Output: median |gyro-predicted - tracked| in px before and after, the estimates, and one line
per pairing hypothesis (image sequences). The frames tracked must lie inside the gyro log
(refused otherwise, naming the frames it covers).

A fit that measured nothing is reported and refused (exit status 1, nothing written, no -w
calibration, no --matches-out): the picture barely moves (median motion under 0.25 px), the fit
leaves more than 70% of the motion unexplained (a gyro of noise, another clip's), the two best
axis maps lie within 10% of each other, or the offset lies within 5% of the search range's edge
(dvs/core/sync/sync_evidence.hpp).
)";

}  // namespace

std::optional<int> parse_args(int argc, char** argv, Args& a) {
  using tools::add_number;
  CLI::App app;
  tools::configure(app, "dvs_sync", kHelp);
  app.add_option("INPUT", a.input, "the recording");
  app.add_option("--sensors", a.sensors);
  add_number(app, "--first", a.first, 0, 1e9);
  add_number(app, "--last", a.last, 1, 1e9);
  std::string shifts;
  app.add_option("--shifts", shifts);
  add_number(app, "--offset-range-ms", a.range_ms, 0, 10000);
  add_number(app, "--step-ms", a.step_ms, 0.01, 1000);
  add_number(app, "--readout-ms", a.readout_ms, 0, 1000);
  app.add_flag("--fixed-readout", a.fixed_readout);
  app.add_option("--axes", a.axes);
  app.add_flag("--estimate-focal", a.estimate_focal);
  add_number(app, "--focal", a.focal_px, 1, 1e6);
  add_number(app, "--camera-fov-deg", a.fov_deg, 1, 179);
  app.add_option("--lens", a.lens);
  add_number(app, "--trim", a.trim, 0.05, 1);
  add_number(app, "--huber", a.huber, 0.01, 1000);
  add_number(app, "--max-corners", a.max_corners, 4, 100000);
  app.add_option("--matches-in", a.matches_in);
  app.add_option("--matches-out", a.matches_out);
  CLI::Option* write = app.add_option("-w,--write-calibration", a.calibration_out)->expected(0, 1);
  tools::OverwriteFlags overwrite;
  tools::add_overwrite_flags(app, overwrite);
  return tools::parse(app, argc, argv, [&] {
    a.overwrite = overwrite.policy();
    a.config_files = tools::config_files(app);
    a.write_calibration = write->count() > 0;
    if (a.input.empty() && !a.calibration_out.empty()) {
      // "dvs_sync -w INPUT": the word after -w is the recording, the file the default one.
      a.input = a.calibration_out;
      a.calibration_out.clear();
    }
    if (a.input.empty()) {
      throw tools::UsageError("no input recording");
    }
    if (!a.lens.empty() && a.estimate_focal) {
      throw tools::UsageError("--lens fixes the focal length: drop --estimate-focal");
    }
    if (a.last >= 0 && a.last <= a.first) {
      throw tools::UsageError("--last must be greater than --first");
    }
    if (!shifts.empty()) {
      const auto colon = shifts.find(':');
      std::string lo = colon == std::string::npos ? "" : shifts.substr(0, colon);
      std::string hi = colon == std::string::npos ? "" : shifts.substr(colon + 1);
      const CLI::Validator whole = tools::integer_in(-1000, 1000);
      if (colon == std::string::npos || !whole(lo).empty() || !whole(hi).empty()) {
        throw tools::UsageError("--shifts: expected A:B, whole numbers in [-1000, 1000], got '" +
                                shifts + "'");
      }
      a.shift_lo = std::stoi(lo);
      a.shift_hi = std::stoi(hi);
    }
    if (a.shift_hi < a.shift_lo) {
      throw tools::UsageError("--shifts A:B needs A <= B");
    }
    if (a.axes != "proper" && a.axes != "all") {
      try {
        core::camera_map_from_orientation(a.axes);
      } catch (const std::invalid_argument& e) {
        throw tools::UsageError(std::string("--axes: ") + e.what());
      }
    }
  });
}

}  // namespace dvs::sync_tool
