// Every tool, run as a user runs it: bad input of every kind named in issue 16 gets a clear
// message and a non-zero exit before any work, and the shared command-line conventions hold.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tool_process.hpp"
#ifdef DVS_RUN_EXE
#include <nlohmann/json.hpp>  // the video tools' reports

#include "dvs/engine/io/weights_file.hpp"  // dvs_train's headers
#endif

namespace dvs::tools::testing {
namespace {

namespace fs = std::filesystem;

void expect_usage_error(const std::string& exe, const std::vector<std::string>& args,
                        const fs::path& dir, const std::string& needle) {
  const ToolRun r = run_tool(exe, args, dir);
  EXPECT_EQ(r.status, 2) << joined(args) << "\n" << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << joined(args) << "\n" << r.err;
}

// Every tool: --version, -h, and an unknown option named as such.
TEST(ToolConventions, VersionHelpAndUnknownOptions) {
  const auto dir = scratch_dir();
  const std::vector<std::pair<std::string, std::string>> tools{
      {"dvs_sysinfo", DVS_SYSINFO_EXE}, {"dvs_capture_example", DVS_CAPTURE_EXAMPLE_EXE},
#ifdef DVS_RUN_EXE
      {"dvs_run", DVS_RUN_EXE},         {"dvs_train", DVS_TRAIN_EXE},
      {"dvs_synth", DVS_SYNTH_EXE},     {"dvs_eval", DVS_EVAL_EXE},
      {"dvs_sync", DVS_SYNC_EXE},
#endif
  };
  for (const auto& [name, exe] : tools) {
    const ToolRun v = run_tool(exe, {"--version"}, dir);
    EXPECT_EQ(v.status, 0) << name;
    EXPECT_EQ(v.out.rfind(name + " 0.1.0 (git ", 0), 0u) << v.out;
    EXPECT_NE(v.out.find(", SIMD "), std::string::npos) << v.out;
    if (name == "dvs_sysinfo" || name == "dvs_run") {  // each tool starting up costs ~0.3 s
      const ToolRun h = run_tool(exe, {"-h"}, dir);
      EXPECT_EQ(h.status, 0) << name;
      EXPECT_NE(h.out.find("--config FILE"), std::string::npos) << name;
    }
    expect_usage_error(exe, {"--bogus=3"}, dir, name + ": error: unknown option --bogus");
  }
  fs::remove_all(dir);
}

#ifdef DVS_RUN_EXE

// A file that is not a video: every refusal below must come before the input is opened.
fs::path junk_input(const fs::path& dir) {
  const fs::path in = dir / "in.mp4";
  std::ofstream(in, std::ios::binary) << std::string(1000, 'x');
  return in;
}

TEST(DvsRunBadInput, NumbersOutOfRangeAreRefusedBeforeAnyWork) {
  const auto dir = scratch_dir();
  const std::string in = junk_input(dir).string(), out = (dir / "out.mp4").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--focal", "1e-9"}, "--focal"},
      {{"--focal", "nan"}, "--focal"},
      {{"--threads", "-5"}, "--threads"},
      {{"--max-frames", "-3"}, "--max-frames"},
      {{"--readout-ms", "1e9"}, "--readout-ms"},
      {{"--time-offset-ms", "1e20"}, "--time-offset-ms"},
      {{"--zoom=0.5"}, "--zoom"},
      {{"--eis-tau-ms", "0"}, "--eis-tau-ms"},
      {{"--eis-lookahead-ms=2000"}, "--eis-lookahead-ms"},
      {{"--gaussian-sigma-ms", "0"}, "--gaussian-sigma-ms"},
      {{"--gaussian-lookahead-ms", "5000"}, "--gaussian-lookahead-ms"},
      {{"--model-warmup", "-1"}, "--model-warmup"},
      {{"--predictor", "kalman"}, "--predictor"},
      {{"--mesh", "1x300"}, "--mesh"},
      {{"-y", "-n"}, "-y and -n"},
      {{"--gcsv", "a.gcsv", "--paper", "b"}, "the sensor log is already a.gcsv"},
  };
  for (const auto& [extra, needle] : cases) {
    std::vector<std::string> args{in, "-o", out};
    args.insert(args.end(), extra.begin(), extra.end());
    expect_usage_error(DVS_RUN_EXE, args, dir, needle);
    EXPECT_FALSE(fs::exists(out));
  }
  expect_usage_error(DVS_RUN_EXE, {in, "-o", out, "second"}, dir, "unexpected argument second");
  // The same through a --config file.
  const fs::path config = dir / "run.ini";
  std::ofstream(config) << "focal = 1e-9\n";
  expect_usage_error(DVS_RUN_EXE, {in, "-o", out, "--config", config.string()}, dir, "--focal");
  fs::remove_all(dir);
}

// A tiny clip with its logs (96x64, 10 frames at 10 fps): DIR/NAME/NAME.mp4, .gcsv, ...
fs::path synth_clip(const fs::path& dir, const std::string& name,
                    const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args{"--out",      dir.string(), "--name",       name,    "--width",
                                "96",         "--height",   "64",           "--fps", "10",
                                "--duration", "1",          "--readout-ms", "20"};
  args.insert(args.end(), extra.begin(), extra.end());
  const ToolRun r = run_tool(DVS_SYNTH_EXE, args, dir);
  EXPECT_EQ(r.status, 0) << r.err;
  return dir / name;
}

TEST(DvsSynthBadInput, OddSizesAndRangesAreRefused) {
  const auto dir = scratch_dir();
  const std::string out = (dir / "clips").string();
  expect_usage_error(DVS_SYNTH_EXE, {"--out", out, "--width", "321"}, dir, "must be even");
  expect_usage_error(DVS_SYNTH_EXE, {"--out", out, "--readout-ms", "1e9"}, dir, "--readout-ms");
  expect_usage_error(DVS_SYNTH_EXE, {"--out", out, "--readout-ms", "50"}, dir,
                     "must not exceed one frame period");
  expect_usage_error(DVS_SYNTH_EXE, {"--out", out, "--gyro-bias", "0,nan,0"}, dir, "--gyro-bias");
  expect_usage_error(DVS_SYNTH_EXE, {"--out", out, "--profile", "flying"}, dir, "--profile");
  expect_usage_error(DVS_SYNTH_EXE, {"--width", "320"}, dir, "--out DIR is required");
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(DvsSynthRerun, LeavesNoStaleFileOfAnEarlierRun) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "clip", {"--ois"});
  ASSERT_TRUE(fs::exists(clip / "clip_ois.txt"));
  std::ofstream(clip / "notes.txt") << "the user's own file";
  synth_clip(dir, "clip", {"-y", "--width", "64", "--height", "48"});
  EXPECT_FALSE(fs::exists(clip / "clip_ois.txt"));  // dvs_run would read it as this clip's OIS
  EXPECT_TRUE(fs::exists(clip / "clip.mp4"));
  EXPECT_EQ(slurp(clip / "notes.txt"), "the user's own file");  // only its own files go
  const auto meta = nlohmann::json::parse(slurp(clip / "synth.json"));
  EXPECT_EQ(meta["width"], 64);
  EXPECT_EQ(meta["height"], 48);
  EXPECT_EQ(meta["ois"], false);
  fs::remove_all(dir);
}

TEST(DvsTrainBadInput, RefusedBeforeTraining) {
  const auto dir = scratch_dir();
  const std::string out = (dir / "w.dvsw").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--stages", "0,0,0"}, "--stages 0,0,0"},
      {{"--stages", "1,2"}, "--stages"},
      {{"--threads", "-5"}, "--threads"},
      {{"--out", (dir / "missing" / "w.dvsw").string()}, "no such folder"},
      {{"--calibration", out}, "pairs with the --paper"},
      {{"--resume", (dir / "none.ckpt").string()}, "--resume"},
      {{"--gyro-corrupt", "offset=-3"}, "--gyro-corrupt"},
      {{"--gyro-corrupt", "lag=3"}, "unknown key 'lag'"},
      {{"--clip-grad-norm", "-1"}, "--clip-grad"},
      {{"--gaussian-base", "500"}, "--gaussian-base: expected SIGMA_MS,LOOKAHEAD_MS"},
      {{"--gaussian-base", "0,1000"}, "sigma must be in [1 ms, 10 s]"},
  };
  for (const auto& [extra, needle] : cases) {
    std::vector<std::string> args{"--synthetic", "1", "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    expect_usage_error(DVS_TRAIN_EXE, args, dir, needle);
  }
  expect_usage_error(DVS_TRAIN_EXE, {"--out", out}, dir, "no training data");
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

// dvs_train options for a tiny sensor-only model: a few updates take well under a second.
std::vector<std::string> tiny_train_args(const std::string& out) {
  return {"--synthetic",
          "1",
          "--sensor-only",
          "--lstm-hidden",
          "8,8",
          "--fc-hidden",
          "8",
          "--batch",
          "2",
          "--clip",
          "10",
          "--out",
          out};
}

TEST(DvsTrainResume, ContinuesTheCheckpointsSchedule) {
  const auto dir = scratch_dir();
  const std::string out = (dir / "w.dvsw").string();
  const std::vector<std::string> common = tiny_train_args(out);
  std::vector<std::string> first = common;
  first.insert(first.end(), {"--stages", "2,1,0", "--max-updates", "1", "--lr", "0.001"});
  const ToolRun a = run_tool(DVS_TRAIN_EXE, first, dir);
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_NE(a.out.find("update 1/3 stage 1"), std::string::npos) << a.out;
  // Without --stages the checkpoint's 2,1,0 (and lr) go on: updates 2 and 3 of 3, not of 450.
  std::vector<std::string> resume = common;
  resume.insert(resume.end(), {"--resume", out + ".ckpt"});
  const ToolRun b = run_tool(DVS_TRAIN_EXE, resume, dir);
  ASSERT_EQ(b.status, 0) << b.err;
  // The halving at update total / 2 = 1 of the checkpoint's total, on its lr (default: 1e-4).
  EXPECT_NE(b.out.find("update 2/3 stage 1 lr 0.0005 "), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("update 3/3 stage 2 lr 0.0005 "), std::string::npos) << b.out;
  EXPECT_EQ(b.out.find("update 4/"), std::string::npos) << b.out;
  // Another schedule for a resumed run is refused, naming both.
  resume.insert(resume.end(), {"--stages", "5,0,0"});
  expect_usage_error(DVS_TRAIN_EXE, resume, dir,
                     "--stages 5,0,0 differs from the checkpoint's 2,1,0");
  fs::remove_all(dir);
}

// Gradient clipping says when it clips; the gyro corruption and AdamW are reported, stored in
// the checkpoint and kept by a resumed run.
TEST(DvsTrainClipAndCorruption, LoggedAndKeptOnResume) {
  const auto dir = scratch_dir();
  const std::string out = (dir / "w.dvsw").string();
  const std::vector<std::string> common = tiny_train_args(out);
  std::vector<std::string> first = common;
  first.insert(first.end(), {"--stages", "2,1,0", "--max-updates", "2", "--clip-grad-norm", "1e-9",
                             "--gyro-corrupt", "offset=20,noise=0.5,seed=3", "--adamw"});
  const ToolRun a = run_tool(DVS_TRAIN_EXE, first, dir);
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_NE(a.out.find("optimizer: AdamW, decoupled weight decay"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("gyro corruption: noise=0.5,bias=0,walk=0,offset=20,seed=3,prob=1"),
            std::string::npos)
      << a.out;
  EXPECT_NE(a.out.find(" clipped\n"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("gradient clipped to norm 1e-09 in 2 of 2 updates"), std::string::npos)
      << a.out;
  std::vector<std::string> resume = common;
  resume.insert(resume.end(), {"--resume", out + ".ckpt"});
  const ToolRun b = run_tool(DVS_TRAIN_EXE, resume, dir);
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_NE(b.out.find("gyro corruption: noise=0.5,bias=0,walk=0,offset=20,seed=3,prob=1"),
            std::string::npos)
      << b.out;
  EXPECT_NE(b.out.find("optimizer: AdamW, decoupled weight decay"), std::string::npos)
      << "the resumed run keeps the checkpoint's optimizer: " << b.out;
  EXPECT_NE(b.out.find("in 1 of 1 updates"), std::string::npos) << b.out;
  resume.insert(resume.end(), {"--gyro-corrupt", "offset=5"});
  expect_usage_error(DVS_TRAIN_EXE, resume, dir, "--gyro-corrupt");
  fs::remove_all(dir);
}

// A Gaussian base is reported, stored in the weights (so dvs_run applies it) and kept by a
// resumed run, which refuses another.
TEST(DvsTrainGaussianBase, StoredInTheWeightsAndKeptOnResume) {
  const auto dir = scratch_dir();
  const std::string out = (dir / "w.dvsw").string();
  const std::vector<std::string> common = tiny_train_args(out);
  std::vector<std::string> first = common;
  first.insert(first.end(),
               {"--stages", "2,1,0", "--max-updates", "2", "--gaussian-base", "300,700"});
  const ToolRun a = run_tool(DVS_TRAIN_EXE, first, dir);
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_NE(a.out.find("base: online Gaussian, sigma 300 ms, look-ahead 700 ms"), std::string::npos)
      << a.out;
  const auto header = engine::io::load_weights(out + ".ckpt").header;
  EXPECT_EQ(header.at("model.base_sigma_ns"), "300000000");
  EXPECT_EQ(header.at("model.base_lookahead_ns"), "700000000");
  std::vector<std::string> resume = common;
  resume.insert(resume.end(), {"--resume", out + ".ckpt"});
  const ToolRun b = run_tool(DVS_TRAIN_EXE, resume, dir);
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_NE(b.out.find("base: online Gaussian, sigma 300 ms"), std::string::npos) << b.out;
  EXPECT_EQ(engine::io::load_weights(out).header.at("model.base_lookahead_ns"), "700000000");
  resume.insert(resume.end(), {"--gaussian-base", "300,900"});
  expect_usage_error(DVS_TRAIN_EXE, resume, dir, "--gaussian-base 300,900 differs");
  fs::remove_all(dir);
}

TEST(DvsEvalBadInput, LengthsPathsAndOutputsAreChecked) {
  const auto dir = scratch_dir();
  const fs::path a = synth_clip(dir, "a");
  const fs::path b = synth_clip(dir, "b", {"--duration", "0.5"});
  const std::string in = (a / "a.mp4").string(), short_clip = (b / "b.mp4").string();
  const std::string in_bytes = slurp(in);
  // Different lengths: refused (the scores would cover the shorter clip only).
  const ToolRun len = run_tool(DVS_EVAL_EXE, {"--input", in, "--stabilized", short_clip}, dir);
  EXPECT_EQ(len.status, 1) << len.err;
  EXPECT_NE(len.err.find("has 10 frames"), std::string::npos) << len.err;
  EXPECT_NE(len.err.find("--max-frames"), std::string::npos) << len.err;
  // A path with the wrong number of poses (the truth has one per gyro sample).
  const ToolRun path =
      run_tool(DVS_EVAL_EXE,
               {"--input", in, "--stabilized", in, "--truth", (a / "intended.csv").string(),
                "--path", (a / "intended.csv").string()},
               dir);
  EXPECT_NE(path.status, 0);
  EXPECT_NE(path.err.find("(--path needs one pose per frame)"), std::string::npos) << path.err;
  // A baseline rendered over its own input: refused, the input left as it was.
  expect_usage_error(
      DVS_EVAL_EXE,
      {"--stabilize", "exponential", "--input", in, "--dataset", a.string(), "--output", in}, dir,
      "--output");
  EXPECT_EQ(slurp(in), in_bytes);
  // Outputs are outputs: a report over an input is refused too.
  expect_usage_error(DVS_EVAL_EXE, {"--input", in, "--stabilized", in, "--json", in}, dir,
                     "--json");
  EXPECT_EQ(slurp(in), in_bytes);
  expect_usage_error(DVS_EVAL_EXE, {"--input", in, "--stabilized", in, "--width", "10"}, dir,
                     "--width");
  expect_usage_error(DVS_EVAL_EXE, {"--input", in, "--stabilized", in, "--dataset", "x"}, dir,
                     "--dataset belongs to --stabilize");
  fs::remove_all(dir);
}

TEST(DvsEvalJson, LabelWithTabAndQuoteGivesValidJson) {
  const auto dir = scratch_dir();
  const fs::path a = synth_clip(dir, "a");
  const std::string in = (a / "a.mp4").string(), json = (dir / "report.json").string();
  const std::string label = "tab\there \"quoted\" back\\slash";
  // --output, the former name of --stabilized, still works with a note.
  const ToolRun r = run_tool(
      DVS_EVAL_EXE,
      {"--input", in, "--output", in, "--width", "96", "--label", label, "--json", json}, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("say --stabilized"), std::string::npos) << r.err;
  const auto report = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(report["label"], label);
  EXPECT_EQ(report["frames"], 10);
  EXPECT_EQ(report["per_frame"].size(), 10u);
  fs::remove_all(dir);
}

TEST(DvsSyncBadInput, UnknownOptionsAndFramesOutsideTheGyro) {
  const auto dir = scratch_dir();
  const fs::path a = synth_clip(dir, "a", {"--duration", "2"});
  const std::string video = (a / "a.mp4").string();
  expect_usage_error(DVS_SYNC_EXE, {video, "--bogus"}, dir, "unknown option --bogus");
  expect_usage_error(DVS_SYNC_EXE, {video, "--trim", "2"}, dir, "--trim");
  expect_usage_error(DVS_SYNC_EXE, {video, "--shifts", "3:1"}, dir, "--shifts");
  // Cut the gyro log at 1.0 s: frames 12..18 (1.2 .. 1.8 s) lie past its end.
  const fs::path gcsv = a / "a.gcsv";
  std::ifstream in(gcsv);
  std::string line, cut;
  bool rows = false;
  double tscale = 1.0;
  while (std::getline(in, line)) {
    if (rows && std::stod(line.substr(0, line.find(','))) * tscale >= 1.0) {
      break;
    }
    if (line.rfind("tscale,", 0) == 0) {
      tscale = std::stod(line.substr(7));
    }
    rows = rows || line.rfind("t,", 0) == 0;
    cut += line + "\n";
  }
  in.close();
  std::ofstream(gcsv) << cut;
  const ToolRun past = run_tool(DVS_SYNC_EXE, {video, "--first", "12", "--last", "18"}, dir);
  EXPECT_EQ(past.status, 1) << past.out << past.err;
  EXPECT_NE(past.err.find("reach outside the gyro log"), std::string::npos) << past.err;
  EXPECT_NE(past.err.find("it covers frames 0.."), std::string::npos) << past.err;
  const ToolRun beyond = run_tool(DVS_SYNC_EXE, {video, "--first", "500"}, dir);
  EXPECT_EQ(beyond.status, 1);
  EXPECT_NE(beyond.err.find("the recording has 20 frames"), std::string::npos) << beyond.err;
  fs::remove_all(dir);
}

// The lens and horizon options of issue 17 (dvs_run, dvs_sync, dvs_synth).
const std::string kLensFixture = std::string(DVS_TEST_DATA_DIR) + "/lens/action_cam_wide_4k.json";

// The same .gcsv without its accelerometer columns (t,gx,gy,gz only).
void drop_accelerometer(const fs::path& gcsv) {
  std::ifstream in(gcsv);
  std::string line, kept;
  bool rows = false;
  while (std::getline(in, line)) {
    if (rows || line.rfind("t,", 0) == 0) {
      std::size_t cut = 0;
      for (int commas = 0; commas < 4 && cut != std::string::npos; ++commas) {
        cut = line.find(',', commas == 0 ? 0 : cut + 1);
      }
      line = line.substr(0, cut);
      rows = true;
    }
    kept += line + "\n";
  }
  in.close();
  ASSERT_NE(kept.find("\nt,gx,gy,gz\n"), std::string::npos) << kept.substr(0, 400);
  std::ofstream(gcsv) << kept;
}

TEST(DvsLensOptions, BadValuesAreUsageErrorsBeforeAnyWork) {
  const auto dir = scratch_dir();
  const std::string in = junk_input(dir).string(), out = (dir / "out.mp4").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--horizon-lock", "99"}, "--horizon-lock: expected a number in [-45, 45], got 99"},
      {{"--horizon-lock=-60"}, "--horizon-lock: expected a number in [-45, 45], got -60"},
      {{"--horizon-lock=level"}, "--horizon-lock: expected a number in [-45, 45], got 'level'"},
      {{"--lens-output", "bogus"}, "--lens-output: expected pinhole or same, got 'bogus'"},
      {{"--lens", out}, "--lens input"},  // an input that is also the output
  };
  for (const auto& [extra, needle] : cases) {
    std::vector<std::string> args{in, "-o", out};
    args.insert(args.end(), extra.begin(), extra.end());
    expect_usage_error(DVS_RUN_EXE, args, dir, needle);
    EXPECT_FALSE(fs::exists(out));
  }
  // "--horizon-lock INPUT": the word is the video, not a bad roll (the junk input then fails to
  // open: exit 1, no usage error).
  const ToolRun level = run_tool(DVS_RUN_EXE, {"--horizon-lock", in, "-o", out}, dir);
  EXPECT_EQ(level.status, 1) << level.err;
  EXPECT_EQ(level.err.find("--horizon-lock"), std::string::npos) << level.err;
  const std::string clips = (dir / "clips").string();
  expect_usage_error(DVS_SYNTH_EXE, {"--out", clips, "--gravity-roll-deg", "60"}, dir,
                     "--gravity-roll-deg");
  expect_usage_error(DVS_SYNTH_EXE, {"--out", clips, "--accel-noise", "-1"}, dir, "--accel-noise");
  EXPECT_FALSE(fs::exists(clips));
  expect_usage_error(DVS_SYNC_EXE, {in, "--lens", kLensFixture, "--estimate-focal"}, dir,
                     "--lens fixes the focal length: drop --estimate-focal");
  fs::remove_all(dir);
}

// The online Gaussian predictor runs end to end and says what it holds back.
TEST(DvsRunPredictors, GaussianRunsAndReportsItsLookAhead) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "g");
  const std::string out = (dir / "out.mp4").string();
  const ToolRun r = run_tool(DVS_RUN_EXE,
                             {(clip / "g.mp4").string(), "-o", out, "--predictor", "gaussian",
                              "--gaussian-sigma-ms", "200", "--gaussian-lookahead-ms", "300"},
                             dir);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("predictor gaussian sensor-only, look-ahead 300 ms"), std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(DvsLensOptions, BadLensFilesAndLogsWithoutAccelerometerFail) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "c");
  const std::string video = (clip / "c.mp4").string(), out = (dir / "out.mp4").string();
  const std::string missing = (dir / "no_such_lens.json").string();
  for (const std::string& exe : {std::string(DVS_RUN_EXE), std::string(DVS_SYNC_EXE)}) {
    std::vector<std::string> args{video, "--lens", missing};
    if (exe == DVS_RUN_EXE) {
      args.insert(args.end(), {"-o", out, "--predictor", "exponential"});
    }
    const ToolRun r = run_tool(exe, args, dir);
    EXPECT_EQ(r.status, 1) << joined(args) << "\n" << r.err;
    EXPECT_NE(r.err.find("--lens: " + missing), std::string::npos) << r.err;
  }
  // A profile for 16:9 on a 96x64 (3:2) clip: refused, naming both sizes.
  const ToolRun aspect = run_tool(
      DVS_RUN_EXE, {video, "-o", out, "--predictor", "exponential", "--lens", kLensFixture}, dir);
  EXPECT_EQ(aspect.status, 1) << aspect.err;
  EXPECT_NE(aspect.err.find("3840x2160"), std::string::npos) << aspect.err;
  EXPECT_NE(aspect.err.find("96x64"), std::string::npos) << aspect.err;
  const ToolRun synth = run_tool(DVS_SYNTH_EXE, {"--out", dir.string(), "--lens", missing}, dir);
  EXPECT_EQ(synth.status, 1) << synth.err;
  EXPECT_NE(synth.err.find(missing), std::string::npos) << synth.err;
  // The horizon lock needs the accelerometer: a log without one is refused by name.
  drop_accelerometer(clip / "c.gcsv");
  const ToolRun lock = run_tool(DVS_RUN_EXE,
                                {video, "-o", out, "--predictor", "exponential", "--sensors",
                                 (clip / "c.gcsv").string(), "--horizon-lock"},
                                dir);
  EXPECT_EQ(lock.status, 1) << lock.err;
  EXPECT_NE(
      lock.err.find("--horizon-lock: " + (clip / "c.gcsv").string() + " has no accelerometer data"),
      std::string::npos)
      << lock.err;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST(DvsLensOptions, SynthWritesTheLensAndRunAppliesItWithTheHorizonLock) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "f",
                                   {"--width", "128", "--height", "72", "--lens", kLensFixture,
                                    "--gravity-roll-deg", "3", "--accel-noise", "0.02"});
  ASSERT_TRUE(fs::exists(clip / "f.lens.json"));
  const auto meta = nlohmann::json::parse(slurp(clip / "synth.json"));
  EXPECT_EQ(meta["lens_profile"], kLensFixture);
  EXPECT_NE(meta["lens"].get<std::string>().find("fisheye"), std::string::npos) << meta["lens"];
  EXPECT_EQ(meta["gravity_roll_deg"], 3.0);
  EXPECT_EQ(meta["accel_noise_m_s2"], 0.02);
  EXPECT_EQ(meta["up_world"].size(), 3u);
  const std::string out = (dir / "out.mp4").string();
  const ToolRun r =
      run_tool(DVS_RUN_EXE,
               {(clip / "f.mp4").string(), "-o", out, "--predictor", "exponential", "--lens",
                (clip / "f.lens.json").string(), "--horizon-lock", "0", "--quiet"},
               dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("(--lens)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(", lens "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("output pinhole"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("horizon lock at 0.00 deg"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("dvs_run: horizon lock on 10 frames"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(out));
  // Without --lens, the profile the .gcsv names (lensprofile,f.lens.json) is read from beside it.
  EXPECT_NE(slurp(clip / "f.gcsv").find("\nlensprofile,f.lens.json\n"), std::string::npos);
  const ToolRun by_log = run_tool(
      DVS_RUN_EXE,
      {(clip / "f.mp4").string(), "-o", out, "-y", "--predictor", "exponential", "--quiet"}, dir);
  ASSERT_EQ(by_log.status, 0) << by_log.err;
  EXPECT_NE(by_log.err.find("(lens profile named by the log)"), std::string::npos) << by_log.err;
  EXPECT_NE(by_log.err.find("named by the log, read from"), std::string::npos) << by_log.err;
  // ... and is an input like any other: no output may overwrite it.
  const ToolRun clash = run_tool(DVS_RUN_EXE,
                                 {(clip / "f.mp4").string(), "-o", out, "-y", "--path-csv",
                                  (clip / "f.lens.json").string(), "--quiet"},
                                 dir);
  EXPECT_EQ(clash.status, 2) << clash.err;
  EXPECT_NE(clash.err.find("it is the lens profile"), std::string::npos) << clash.err;
  // A rerun without --lens removes the profile of the earlier run (dvs_run would find a clip's
  // lens by it) and names none.
  synth_clip(dir, "f", {"-y", "--width", "128", "--height", "72"});
  EXPECT_FALSE(fs::exists(clip / "f.lens.json"));
  EXPECT_EQ(slurp(clip / "f.gcsv").find("lensprofile"), std::string::npos);
  fs::remove_all(dir);
}

#endif  // DVS_RUN_EXE

}  // namespace
}  // namespace dvs::tools::testing
