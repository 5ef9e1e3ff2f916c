#include "options.hpp"

#include <iostream>

#include "dvs/tools/cli.hpp"

namespace dvs::eval_tool {
namespace {

using tools::UsageError;

constexpr const char* kHelp = R"(usage:
  dvs_eval --input IN.mp4 --stabilized OUT.mp4 [options]  metrics of OUT as a stabilization of IN
  dvs_eval --stabilize METHOD --input IN.mp4 --dataset DIR --output OUT.mp4 [options]
                                                          render a gyro-only baseline

metrics (docs/architecture.md §7): gray frames at --width px, SIFT + 0.7 ratio test + RANSAC homography
input->output per frame: distortion (singular value ratio, worst frame), FOV ratio (1 / scale),
correlation (patch NCC of the warped input vs the output); stability (low-frequency energy of the
chained output->output homographies, translation and rotation averaged). Frames whose matching
fails are counted, never filled in. IN and OUT must have the same number of frames (refused
otherwise; --max-frames N scores the first N of both when each has at least N).
  --stabilized FILE     the stabilized video to score (--output, its former name, still works
                        here but is read, not written: a note says so)
  --label TEXT          name in the table (the output's file name)
  --json FILE           write the report (per-frame values included)
  --width PX            working width, 64..7680 (640)
  --max-frames N        evaluate the first N frames only (N >= 1)
  --truth FILE          true intended path CSV (t_ns,qx,qy,qz,qw), e.g. dvs_synth's intended.csv
  --path FILE           the stabilized output's camera path: dvs_run's --path-csv as written
                        (its virtual poses) or a pose CSV (t_ns,qx,qy,qz,qw), one pose per frame
                        of the stabilized video (refused otherwise)
  --focal PX            focal length in the video's pixels, in [1, 1e6] (1511.8), for the residual
                        and for the
                        path stability: the stability score of --path's ideal pinhole views, free
                        of the matcher's error (reported beside the measured one)
  --plot FILE.png       plot the paths per axis (--path, --truth, and --real when given)
  --real FILE           the real camera path, for the plot (dvs_run's --path-csv: its real poses)
  --side-by-side FILE   write input | output side by side as a video
  --image-motion        also the high-frequency image motion of input and output, from KLT
                        tracks (px at --width, after removing a 0.25 s low-pass); the output's
                        divided by --zoom (default 1, in [1, 4]) so both are at the input's
                        scale

stabilize:
  --stabilize METHOD    none | exponential | gaussian
  --dataset PATH        the sensor log: a paper-layout folder (dvs_synth writes one), a .gcsv, a
                        dvs-sensors CSV or a phone capture, read as dvs_run reads it
  --calibration FILE    its calibration (default: the one beside it, if any)
  --width-over-focal R  W / f of the camera, in [0.05, 20] (1.27); the principal point is the
                        frame centre
  --zoom Z              crop of the virtual camera, in [1, 4] (1.15)
  --output FILE         the rendered baseline video (never one of the inputs: refused)
  --path-out FILE       write the virtual path (one pose per frame centre)
  --real-out FILE       write the real path at the frame centres
  --codec C             mp4v | h264 (mp4v)
Outputs (--json, --plot, --side-by-side, --output, --path-out, --real-out) may not be an input,
a file the recording is read from or another output: refused with exit status 2 before any work.
Each is written under a temporary name and renamed when complete.
  -y, --overwrite       replace outputs that exist (default: refuse, exit status 2)
  -n                    never replace an existing file (exit status 2 when one exists)
)";

}  // namespace

std::optional<int> parse_args(int argc, char** argv, Args& a) {
  using tools::add_number;
  CLI::App app;
  tools::configure(app, "dvs_eval", kHelp);
  app.add_option("--input", a.input);
  app.add_option("--stabilized", a.stabilized);
  app.add_option("--output", a.output);
  app.add_option("--label", a.label);
  app.add_option("--json", a.json);
  add_number(app, "--width", a.width, 64, 7680);
  add_number(app, "--max-frames", a.max_frames, 1, 1e12);
  app.add_option("--truth", a.truth);
  app.add_option("--path", a.path);
  add_number(app, "--focal", a.focal_px, 1, 1e6);
  app.add_option("--plot", a.plot);
  app.add_option("--real", a.real);
  app.add_option("--side-by-side", a.side_by_side);
  app.add_flag("--image-motion", a.image_motion);
  app.add_option("--stabilize", a.stabilize);
  app.add_option("--dataset", a.dataset);
  app.add_option("--calibration", a.calibration);
  add_number(app, "--width-over-focal", a.width_over_focal, 0.05, 20);
  add_number(app, "--zoom", a.zoom, 1, 4);
  app.add_option("--path-out", a.path_out);
  app.add_option("--real-out", a.real_out);
  app.add_option("--codec", a.codec);
  if (argc == 1) {
    std::cout << app.help();
    return 2;
  }
  tools::OverwriteFlags overwrite;
  tools::add_overwrite_flags(app, overwrite);
  return tools::parse(app, argc, argv, [&] {
    a.overwrite = overwrite.policy();
    a.config_files = tools::config_files(app);
    const auto only_for = [&](const char* mode, std::initializer_list<const char*> names) {
      for (const char* name : names) {
        if (app.count(name) > 0) {
          throw UsageError(std::string(name) + " belongs to " + mode);
        }
      }
    };
    if (!a.stabilize.empty()) {
      only_for("the metrics (without --stabilize)",
               {"--stabilized", "--label", "--json", "--width", "--max-frames", "--truth", "--path",
                "--focal", "--plot", "--real", "--side-by-side", "--image-motion"});
      for (const auto& [name, value] :
           {std::pair<const char*, const std::string*>{"--input", &a.input},
            {"--dataset", &a.dataset},
            {"--output", &a.output}}) {
        if (value->empty()) {
          throw UsageError(std::string("--stabilize needs ") + name);
        }
      }
      return;
    }
    only_for("--stabilize", {"--dataset", "--calibration", "--width-over-focal", "--path-out",
                             "--real-out", "--codec"});
    if (!a.output.empty()) {
      if (!a.stabilized.empty()) {
        throw UsageError("--output and --stabilized name the same thing here: give one");
      }
      std::cerr << "dvs_eval: note: --output names the video to score here, which is read, not "
                   "written; say --stabilized\n";
      a.stabilized = a.output;
      a.output.clear();
    }
    if (a.input.empty()) {
      throw UsageError("missing --input");
    }
    if (a.stabilized.empty()) {
      throw UsageError("missing --stabilized");
    }
    if (a.truth.empty() != a.path.empty()) {
      throw UsageError("--truth and --path go together");
    }
    if (!a.plot.empty() && a.path.empty() && a.real.empty() && a.truth.empty()) {
      throw UsageError("--plot needs --path, --real or --truth");
    }
  });
}

}  // namespace dvs::eval_tool
