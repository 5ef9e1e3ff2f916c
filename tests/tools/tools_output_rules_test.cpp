// Issue 32, run as a user runs the tools: every "Files lost" and "Reads with no bound" case of the
// issue gets a refusal (non-zero exit, a message naming the file and the cause) and leaves every
// input byte for byte as it was. The never-lose-a-file rules themselves are unit-tested in
// tests/core/io/output_file_test.cpp; these check that every tool and every output use them.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "tool_process.hpp"

namespace dvs::tools::testing {
namespace {

namespace fs = std::filesystem;

// Every regular file under `dir` (recursively) with its bytes, to compare before and after.
std::map<fs::path, std::string> snapshot(const fs::path& dir) {
  std::map<fs::path, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name != ".tool_stdout.txt" && name != ".tool_stderr.txt")
      files[e.path()] = slurp(e.path());
  }
  return files;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Hidden files other than the runner's own output captures: a temporary left behind.
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> left;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (has(name, ".dvs-"))
      left.push_back(e.path().string());
  }
  return left;
}

// Runs a tool expecting a refusal: exit `status`, every needle in stderr, no file of `dir`
// changed, none added but `allowed_new`, and no temporary left.
void expect_refused(const std::string& exe, const std::vector<std::string>& args,
                    const fs::path& dir, int status, const std::vector<std::string>& needles) {
  const auto before = snapshot(dir);
  const ToolRun r = run_tool(exe, args, dir);
  EXPECT_EQ(r.status, status) << joined(args) << "\n" << r.err;
  for (const std::string& n : needles)
    EXPECT_TRUE(has(r.err, n)) << "expected '" << n << "' from " << joined(args) << "\n" << r.err;
  const auto after = snapshot(dir);
  EXPECT_EQ(after.size(), before.size()) << joined(args);
  for (const auto& [path, bytes] : before) {
    const auto it = after.find(path);
    EXPECT_TRUE(it != after.end() && it->second == bytes) << path << " changed: " << joined(args);
  }
  EXPECT_TRUE(temporaries(dir).empty()) << temporaries(dir).front();
}

// A tiny clip with its logs (128x72, 16:9 as the paper layout's intrinsics; 10 frames at 10 fps):
// DIR/NAME/NAME.mp4, .gcsv, the paper layout's NAME_frame.txt and NAME_gyro.txt, ...
fs::path synth_clip(const fs::path& dir, const std::string& name) {
  const ToolRun r = run_tool(DVS_SYNTH_EXE,
                             {"--out", dir.string(), "--name", name, "--width", "128", "--height",
                              "72", "--fps", "10", "--duration", "1", "--readout-ms", "20"},
                             dir);
  EXPECT_EQ(r.status, 0) << r.err;
  return dir / name;
}

// AddressSanitizer reserves terabytes of shadow address space when a tool starts, so an
// address-space limit would stop every sanitized run before main; there the time limit alone
// bounds a read without end (it then fails as a time-out, status -2).
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSpaceLimitWorks = false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSpaceLimitWorks = false;
#else
constexpr bool kAddressSpaceLimitWorks = true;
#endif
#else
constexpr bool kAddressSpaceLimitWorks = true;
#endif

// A run with a time limit and an address-space limit: a read without end fails (or is killed)
// instead of taking the machine. status -1: killed by a signal; -2: timed out.
ToolRun run_bounded(const std::string& exe, const std::vector<std::string>& args,
                    const fs::path& dir, int seconds, rlim_t address_space) {
  const auto out_file = dir / ".tool_stdout.txt";
  const auto err_file = dir / ".tool_stderr.txt";
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (kAddressSpaceLimitWorks) {
      const rlimit lim{address_space, address_space};
      ::setrlimit(RLIMIT_AS, &lim);
    }
    std::vector<std::string> copy = args;
    std::string name = exe;
    std::vector<char*> argv{name.data()};
    for (auto& a : copy)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    if (!freopen(err_file.c_str(), "w", stderr) || !freopen(out_file.c_str(), "w", stdout))
      ::_exit(127);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  ToolRun r;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      r.status = -2;
      r.err = slurp(err_file);
      return r;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out_file);
  r.err = slurp(err_file);
  return r;
}

const std::string kWeights = std::string(DVS_SOURCE_DIR) + "/weights/dvs_default.dvsw";

// --- Files lost ---------------------------------------------------------------------------------

// dvs_sync --matches-out and -w (even with -y) onto the input video or its log.
TEST(OutputRulesSync, NoOutputReplacesTheVideoOrItsLog) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "c");
  const std::string video = (clip / "c.mp4").string(), log = (clip / "c.gcsv").string();
  expect_refused(DVS_SYNC_EXE, {video, "--matches-out", video}, dir, 2, {"it is the input"});
  expect_refused(DVS_SYNC_EXE, {video, "--matches-out", log}, dir, 2,
                 {"c.gcsv", "file of the recording"});
  expect_refused(DVS_SYNC_EXE, {video, "-w", video, "-y"}, dir, 2, {"it is the input"});
  expect_refused(DVS_SYNC_EXE, {video, "-w", log, "-y"}, dir, 2, {"file of the recording"});
  // An existing match file or calibration is kept without -y, and with -n.
  std::ofstream(dir / "m.csv") << "mine";
  std::ofstream(clip / "c.calib.txt") << "mine";
  expect_refused(DVS_SYNC_EXE, {video, "--matches-out", (dir / "m.csv").string()}, dir, 2,
                 {"m.csv", "exists already", "-y"});
  expect_refused(DVS_SYNC_EXE, {video, "-w", "-n"}, dir, 2, {"c.calib.txt", "-n never replaces"});
  fs::remove_all(dir);
}

// dvs_eval --path-out onto the gyro log, and --json, --side-by-side, --output over existing files.
TEST(OutputRulesEval, NoOutputReplacesALogOrAnExistingFileWithoutY) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "c");
  const std::string video = (clip / "c.mp4").string();
  const std::vector<std::string> stabilize{"--stabilize", "eis",       "--input",
                                           video,         "--dataset", clip.string()};
  auto with = [](std::vector<std::string> v, const std::vector<std::string>& more) {
    v.insert(v.end(), more.begin(), more.end());
    return v;
  };
  const std::string out = (dir / "out.mp4").string();
  for (const char* log : {"c_gyro.txt", "c_frame.txt"}) {
    expect_refused(DVS_EVAL_EXE,
                   with(stabilize, {"--output", out, "--path-out", (clip / log).string(), "-y"}),
                   dir, 2, {log, "file of the recording"});
  }
  std::ofstream(dir / "old.mp4") << "old video";
  expect_refused(DVS_EVAL_EXE, with(stabilize, {"--output", (dir / "old.mp4").string()}), dir, 2,
                 {"old.mp4", "exists already"});
  // The metrics' outputs: a real stabilized video to score first.
  ASSERT_EQ(run_tool(DVS_EVAL_EXE, with(stabilize, {"--output", out}), dir).status, 0);
  const std::vector<std::string> metrics{"--input", video, "--stabilized", out};
  for (const auto& [option, name] : std::vector<std::pair<std::string, std::string>>{
           {"--json", "old.json"}, {"--side-by-side", "old_sbs.mp4"}}) {
    const std::string existing = (dir / name).string();
    std::ofstream(existing) << "the user's file";
    expect_refused(DVS_EVAL_EXE, with(metrics, {option, existing}), dir, 2, {"exists already"});
    expect_refused(DVS_EVAL_EXE, with(metrics, {option, existing, "-n"}), dir, 2,
                   {"-n never replaces"});
    const ToolRun yes = run_tool(DVS_EVAL_EXE, with(metrics, {option, existing, "-y"}), dir);
    EXPECT_EQ(yes.status, 0) << yes.err;
    EXPECT_NE(slurp(existing), "the user's file");
  }
  fs::remove_all(dir);
}

// dvs_run --path-csv with -y onto the weights in use through $DVS_WEIGHTS, a phone capture's
// gyro.txt / framestamp.txt and a paper folder's logs.
TEST(OutputRulesRun, PathCsvNeverReplacesAFileTheRunReads) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "c");
  fs::copy_file(kWeights, dir / "w.dvsw");
  ::setenv("DVS_WEIGHTS", (dir / "w.dvsw").c_str(), 1);
  const std::string out = (dir / "out.mp4").string();
  expect_refused(
      DVS_RUN_EXE,
      {(clip / "c.mp4").string(), "-o", out, "-y", "--path-csv", (dir / "w.dvsw").string()}, dir, 2,
      {"w.dvsw", "weight file in use"});
  ::unsetenv("DVS_WEIGHTS");
  fs::create_directories(dir / "phone");
  for (const char* f : {"gyro.txt", "framestamp.txt"})
    fs::copy_file(fs::path(DVS_TEST_DATA_DIR) / "phone" / f, dir / "phone" / f);
  for (const char* f : {"gyro.txt", "framestamp.txt"}) {
    expect_refused(DVS_RUN_EXE,
                   {"--phone", (dir / "phone").string(), "-o", out, "-y", "--predictor",
                    "exponential", "--path-csv", (dir / "phone" / f).string()},
                   dir, 2, {f, "file of the recording"});
  }
  for (const char* f : {"c_gyro.txt", "c_frame.txt"}) {
    expect_refused(DVS_RUN_EXE,
                   {"--paper", clip.string(), "-o", out, "-y", "--predictor", "exponential",
                    "--path-csv", (clip / f).string()},
                   dir, 2, {f, "file of the recording"});
  }
  fs::remove_all(dir);
}

// A character device, a FIFO and links to them are never replaced by a regular file, with -y
// neither, and the message says what they are instead of "give -y".
TEST(OutputRulesRun, DevicesAndFifosAreNeverReplaced) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "c");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  fs::create_symlink("/dev/null", dir / "null_link");
  fs::create_symlink(dir / "fifo", dir / "fifo_link");
  const std::string in = (clip / "c.mp4").string(), out = (dir / "out.mp4").string();
  for (const auto& [node, kind] : std::vector<std::pair<std::string, std::string>>{
           {(dir / "fifo").string(), "FIFO"},
           {(dir / "fifo_link").string(), "FIFO"},
           {(dir / "null_link").string(), "character device"}}) {
    for (const char* option : {"--path-csv", "--plot", "-o"}) {
      std::vector<std::string> args{in, "-y", "--predictor", "exponential", option, node};
      if (std::string(option) != "-o") {
        args.push_back("-o");
        args.push_back(out);
      }
      const ToolRun r = run_tool(DVS_RUN_EXE, args, dir);
      EXPECT_EQ(r.status, 2) << joined(args) << "\n" << r.err;
      EXPECT_TRUE(has(r.err, kind) && has(r.err, "not a regular file") && !has(r.err, "give -y"))
          << r.err;
    }
  }
  struct stat st {};
  ASSERT_EQ(::lstat((dir / "fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  ASSERT_EQ(::lstat((dir / "null_link").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  EXPECT_FALSE(fs::exists(out));
  // dvs_sync and dvs_eval refuse them too.
  const ToolRun sync = run_tool(DVS_SYNC_EXE, {in, "--matches-out", (dir / "fifo").string()}, dir);
  EXPECT_EQ(sync.status, 2) << sync.err;
  EXPECT_TRUE(has(sync.err, "FIFO")) << sync.err;
  fs::remove_all(dir);
}

// A signal in the middle of a run (SIGQUIT, SIGHUP, SIGPIPE as from `| head`) leaves no hidden
// temporary and no output; after SIGKILL the next run in the folder removes the dead run's one.
TEST(OutputRulesRun, SignalsLeaveNoTemporary) {
  const auto dir = scratch_dir();
  const ToolRun made = run_tool(DVS_SYNTH_EXE,
                                {"--out", dir.string(), "--name", "long", "--width", "320",
                                 "--height", "240", "--fps", "30", "--duration", "8"},
                                dir);
  ASSERT_EQ(made.status, 0) << made.err;
  const std::string in = (dir / "long" / "long.mp4").string();
  for (int sig : {SIGQUIT, SIGHUP, SIGPIPE, SIGTERM, SIGKILL}) {
    fs::create_directories(dir / "out");
    const std::string out = (dir / "out" / "o.mp4").string();
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      if (!freopen((dir / ".tool_stderr.txt").c_str(), "w", stderr))
        ::_exit(127);
      ::execl(DVS_RUN_EXE, DVS_RUN_EXE, in.c_str(), "-o", out.c_str(), "--predictor", "exponential",
              "--threads", "1", "--quiet", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // Wait for the temporary to appear (the encode has begun), then signal.
    bool started = false;
    for (int i = 0; i < 3000 && !started; ++i) {
      started = !temporaries(dir / "out").empty();
      if (!started)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ::kill(pid, sig);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(started) << "signal " << sig << ": no temporary seen (the run ended first?)";
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << sig << ": " << status;
    EXPECT_FALSE(fs::exists(out)) << "signal " << sig;
    if (sig == SIGKILL) {
      ASSERT_EQ(temporaries(dir / "out").size(), 1u);
      std::ofstream(dir / "out" / "o.mp4.tmp") << "the user's file";  // not ours: kept
      const ToolRun next = run_tool(DVS_RUN_EXE,
                                    {in, "-o", (dir / "out" / "next.mp4").string(), "--predictor",
                                     "exponential", "--max-frames", "2", "--quiet"},
                                    dir);
      EXPECT_EQ(next.status, 0) << next.err;
      EXPECT_EQ(slurp(dir / "out" / "o.mp4.tmp"), "the user's file");
    }
    EXPECT_TRUE(temporaries(dir / "out").empty()) << "signal " << sig;
    fs::remove_all(dir / "out");
  }
  fs::remove_all(dir);
}

// dvs_eval --json and dvs_sync --matches-out on a full disk: an error with the errno text, the
// old file whole (they wrote in place and left it truncated).
TEST(OutputRulesFullDisk, OldFilesStayWhole) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "c");
  const std::string video = (clip / "c.mp4").string();
  const fs::path disk = dir / "disk";
  fs::create_directories(disk);
  if (::mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=8k") != 0) {
    fs::remove_all(dir);
    GTEST_SKIP() << "cannot mount a tmpfs here (needs CAP_SYS_ADMIN)";
  }
  const std::string old_json(3000, 'j'), old_matches = "dvs-matches,1\n" + std::string(2900, '#');
  std::ofstream(disk / "r.json") << old_json;
  std::ofstream(disk / "m.csv") << old_matches;
  // Fill the rest, so that no new file of more than a page fits.
  for (int i = 0; i < 16; ++i)
    std::ofstream(disk / ("fill" + std::to_string(i))) << std::string(4096, 'f');
  const std::string out = (dir / "out.mp4").string();
  ASSERT_EQ(run_tool(DVS_EVAL_EXE,
                     {"--stabilize", "eis", "--input", video, "--dataset", clip.string(),
                      "--output", out},
                     dir)
                .status,
            0);
  const ToolRun eval = run_tool(
      DVS_EVAL_EXE,
      {"--input", video, "--stabilized", out, "--json", (disk / "r.json").string(), "-y"}, dir);
  EXPECT_EQ(eval.status, 1) << eval.err;
  EXPECT_TRUE(has(eval.err, "r.json") && has(eval.err, "No space left on device")) << eval.err;
  EXPECT_EQ(slurp(disk / "r.json"), old_json);
  const ToolRun sync =
      run_tool(DVS_SYNC_EXE, {video, "--matches-out", (disk / "m.csv").string(), "-y"}, dir);
  EXPECT_EQ(sync.status, 1) << sync.err;
  EXPECT_TRUE(has(sync.err, "m.csv") && has(sync.err, "No space left on device")) << sync.err;
  EXPECT_EQ(slurp(disk / "m.csv"), old_matches);
  EXPECT_TRUE(temporaries(disk).empty());
  ::umount(disk.c_str());
  fs::remove_all(dir);
}

// --- Silently ignored (issue 32 item 5) --------------------------------------------------------

// --crf and --preset with --codec mp4v (which has neither) are refused before any work.
TEST(SilentlyIgnored, CodecOptionsThatDoNotApplyAreRefused) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "c");
  const std::string in = (clip / "c.mp4").string(), out = (dir / "out.mp4").string();
  for (const auto& option : std::vector<std::vector<std::string>>{
           {"--crf", "20"}, {"--preset", "slow"}, {"--preset", "no-such"}}) {
    std::vector<std::string> args{in, "-o", out, "--codec", "mp4v", "--predictor", "exponential"};
    args.insert(args.end(), option.begin(), option.end());
    expect_refused(DVS_RUN_EXE, args, dir, 1, {"out.mp4", "does not apply to the mp4v encoder"});
  }
  fs::remove_all(dir);
}

// Encoder options that the chosen encoder would ignore: a usage error naming both options.
TEST(SilentlyIgnored, EncoderOptionsThatContradictAreUsageErrors) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "c");
  const std::string in = (clip / "c.mp4").string(), out = (dir / "out.mp4").string();
  expect_refused(DVS_RUN_EXE, {in, "-o", out, "--crf", "18", "--bitrate", "2M"}, dir, 2,
                 {"--crf and --bitrate contradict each other"});
  expect_refused(DVS_RUN_EXE, {in, "-o", out, "--codec", "mp4v", "--pix-fmt", "yuv420p10le"}, dir,
                 2, {"--pix-fmt yuv420p10le does not apply to --codec mp4v"});
  // --bitrate alone still runs.
  const ToolRun r = run_tool(
      DVS_RUN_EXE, {in, "-o", out, "--bitrate", "2M", "--predictor", "none", "--quiet"}, dir);
  EXPECT_EQ(r.status, 0) << r.err;
  fs::remove_all(dir);
}

// horizon-lock = true in a --config file (the help says flags take true or false) holds the
// horizon level; false holds none.
TEST(SilentlyIgnored, HorizonLockTakesTrueOrFalse) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "c");
  const std::string in = (clip / "c.mp4").string();
  for (const auto& [value, locked] :
       std::vector<std::pair<std::string, bool>>{{"true", true}, {"false", false}}) {
    std::ofstream(dir / "c.toml") << "horizon-lock = " << value
                                  << "\npredictor = \"exponential\"\n";
    const ToolRun r = run_tool(DVS_RUN_EXE,
                               {in, "-o", (dir / ("o_" + value + ".mp4")).string(), "--config",
                                (dir / "c.toml").string(), "--quiet"},
                               dir);
    EXPECT_EQ(r.status, 0) << value << ": " << r.err;
    EXPECT_EQ(has(r.err, "horizon lock at 0.00 deg"), locked) << value << ": " << r.err;
  }
  fs::remove_all(dir);
}

// A text file and a picture given as the video (with a log beside them) are refused, not decoded
// by FFmpeg's text or image demuxers and stabilized.
TEST(SilentlyIgnored, TextAndImagesAreNotVideos) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "c");
  std::ofstream(dir / "notes.nfo") << slurp(fs::path(DVS_SOURCE_DIR) / "README.md");
  fs::copy_file(fs::path(DVS_SOURCE_DIR) / "docs/img/gauss1s_jitter_vs_fov_real.png",
                dir / "picture.mp4");
  for (const char* stem : {"notes", "picture"})
    fs::copy_file(clip / "c.gcsv", dir / (std::string(stem) + ".gcsv"));
  const std::string out = (dir / "out.mp4").string();
  expect_refused(DVS_RUN_EXE, {(dir / "notes.nfo").string(), "-o", out, "--predictor", "none"}, dir,
                 1, {"notes.nfo: not a video: FFmpeg reads it as text"});
  expect_refused(DVS_RUN_EXE, {(dir / "picture.mp4").string(), "-o", out, "--predictor", "none"},
                 dir, 1, {"picture.mp4: not a video: FFmpeg reads it as an image (png_pipe)"});
  fs::remove_all(dir);
}

// A video cut short (a copy that stopped half-way: its header still counts every frame) is
// refused naming the file and both counts, not stabilized short with a note about the log;
// --allow-partial writes the frames it holds.
TEST(SilentlyIgnored, ATruncatedVideoIsRefused) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "c");
  // Matroska keeps its duration at the front, so a file cut in half still opens.
  const ToolRun whole = run_tool(DVS_RUN_EXE,
                                 {(clip / "c.mp4").string(), "-o", (dir / "whole.mkv").string(),
                                  "--predictor", "none", "--quiet"},
                                 dir);
  ASSERT_EQ(whole.status, 0) << whole.err;
  const std::string bytes = slurp(dir / "whole.mkv");
  std::ofstream(dir / "half.mkv", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  fs::copy_file(clip / "c.gcsv", dir / "half.gcsv");
  fs::remove(dir / "whole.mkv");
  const std::string in = (dir / "half.mkv").string(), out = (dir / "out.mp4").string();
  expect_refused(DVS_RUN_EXE, {in, "-o", out, "--predictor", "none"}, dir, 1,
                 {"half.mkv: the video is short or damaged: the container reports 10 frames, the "
                  "file holds ",
                  "(FFmpeg: End of file)", "--allow-partial"});
  const ToolRun r = run_tool(
      DVS_RUN_EXE, {in, "-o", out, "--predictor", "none", "--allow-partial", "--quiet"}, dir);
  EXPECT_EQ(r.status, 0) << r.err;
  const std::size_t at = r.err.find("the file holds ");
  ASSERT_NE(at, std::string::npos) << r.err;
  const long held = std::stol(r.err.substr(at + 15));
  EXPECT_GT(held, 0);
  EXPECT_LT(held, 10);
  EXPECT_TRUE(has(r.err, "dvs_run: " + std::to_string(held) + " frames in ")) << r.err;
  EXPECT_FALSE(has(r.err, "the sensor log times")) << r.err;
  EXPECT_TRUE(fs::exists(out));
  fs::remove_all(dir);
}

// A folder or a FIFO given as a file input is named for what it is, not "no such file" or "not
// readable (missing?)", and a --config FIFO is not opened (that blocked).
TEST(MisleadingWording, FoldersAndFifosAreNamedForWhatTheyAre) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "c");
  fs::create_directories(dir / "folder");
  ASSERT_EQ(::mkfifo((dir / "pipe").c_str(), 0600), 0);
  const std::string in = (clip / "c.mp4").string(), out = (dir / "out.mp4").string();
  struct Case {
    std::string option;
    int status;
    std::string folder, fifo;
  };
  for (const Case& c : std::vector<Case>{
           {"--weights", 1, "is a folder, expected a .dvsw file", "is a FIFO (named pipe)"},
           {"--config", 2, "(--config file): is a folder", "(--config file): is a FIFO"},
           {"--gcsv", 1, "expected a readable file, found a folder",
            "expected a readable file, found a FIFO (named pipe)"},
           {"--calibration", 1, "expected a readable file, found a folder",
            "expected a readable file, found a FIFO (named pipe)"}}) {
    for (const auto& [node, needle] : {std::pair{"folder", c.folder}, std::pair{"pipe", c.fifo}}) {
      // --weights is read by the learned predictor only.
      const std::string predictor = c.option == "--weights" ? "learned" : "exponential";
      const std::vector<std::string> args{
          in, "-o", out, "--predictor", predictor, c.option, (dir / node).string()};
      const ToolRun r = run_bounded(DVS_RUN_EXE, args, dir, 30, 4 * (rlim_t(1) << 30));
      EXPECT_EQ(r.status, c.status) << joined(args) << "\n" << r.err;
      EXPECT_TRUE(has(r.err, needle)) << "expected '" << needle << "' from " << joined(args) << "\n"
                                      << r.err;
      EXPECT_FALSE(fs::exists(out)) << joined(args);
      fs::remove(out);
    }
  }
  fs::remove_all(dir);
}

// --- Reads with no bound ------------------------------------------------------------------------

constexpr rlim_t kOneGiB = rlim_t(1) << 30;

// dvs_run /dev/zero (and a FIFO, a 2 GB file of zeros as the input): a refusal within seconds
// and a gigabyte of address space.
TEST(BoundedReads, InputsThatNeverEndAreRefused) {
  const auto dir = scratch_dir();
  ASSERT_EQ(::mkfifo((dir / "fifo.mp4").c_str(), 0600), 0);
  { std::ofstream zeros(dir / "zeros.mp4"); }
  fs::resize_file(dir / "zeros.mp4", std::uintmax_t(2) << 30);  // sparse
  const std::string out = (dir / "out.mp4").string();
  for (const std::string& in :
       {std::string("/dev/zero"), (dir / "fifo.mp4").string(), (dir / "zeros.mp4").string()}) {
    for (const std::string& exe : {std::string(DVS_RUN_EXE), std::string(DVS_SYNC_EXE)}) {
      std::vector<std::string> args{in};
      if (exe == DVS_RUN_EXE)
        args.insert(args.end(), {"-o", out, "--predictor", "exponential"});
      const ToolRun r = run_bounded(exe, args, dir, 20, 2 * kOneGiB);
      EXPECT_EQ(r.status, 1) << exe << " " << in << ": " << r.err;
      EXPECT_TRUE(has(r.err, in)) << r.err;
    }
  }
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

// --config /dev/zero, --lens /dev/zero, a 3 GB sparse weight file, and a large file without the
// magic number: refused before their body is read, naming the file and the limit.
TEST(BoundedReads, ConfigLensAndWeightsAreCheckedBeforeTheyAreRead) {
  const auto dir = scratch_dir();
  const fs::path clip = synth_clip(dir, "c");
  const std::string in = (clip / "c.mp4").string(), out = (dir / "out.mp4").string();
  auto run = [&](const std::string& exe, std::vector<std::string> args) {
    return run_bounded(exe, args, dir, 20, 2 * kOneGiB);
  };
  for (const std::string& exe : {std::string(DVS_RUN_EXE), std::string(DVS_SYNC_EXE),
                                 std::string(DVS_EVAL_EXE), std::string(DVS_SYNTH_EXE)}) {
    const ToolRun r = run(exe, {"--config", "/dev/zero"});
    EXPECT_EQ(r.status, 2) << exe << ": " << r.err;
    EXPECT_TRUE(has(r.err, "/dev/zero (--config file): is a character device")) << r.err;
  }
  { std::ofstream(dir / "big.toml"); }
  fs::resize_file(dir / "big.toml", std::uintmax_t(3) << 30);
  const ToolRun big = run(DVS_RUN_EXE, {in, "-o", out, "--config", (dir / "big.toml").string()});
  EXPECT_EQ(big.status, 2) << big.err;
  EXPECT_TRUE(has(big.err, "big.toml") && has(big.err, "1 MiB")) << big.err;
  const ToolRun lens =
      run(DVS_RUN_EXE, {in, "-o", out, "--predictor", "exponential", "--lens", "/dev/zero"});
  EXPECT_EQ(lens.status, 1) << lens.err;
  EXPECT_TRUE(has(lens.err, "/dev/zero (lens profile): is a character device")) << lens.err;
  {
    std::ofstream(dir / "huge.dvsw") << "DVSW";
    std::ofstream(dir / "zeros.dvsw");
  }
  fs::resize_file(dir / "huge.dvsw", std::uintmax_t(3) << 30);
  fs::resize_file(dir / "zeros.dvsw", 64u << 20);
  const ToolRun huge = run(DVS_RUN_EXE, {in, "-o", out, "--weights", (dir / "huge.dvsw").string()});
  EXPECT_EQ(huge.status, 1) << huge.err;
  EXPECT_TRUE(has(huge.err, "huge.dvsw") && has(huge.err, "more than the 256 MiB")) << huge.err;
  const ToolRun zeros =
      run(DVS_RUN_EXE, {in, "-o", out, "--weights", (dir / "zeros.dvsw").string()});
  EXPECT_EQ(zeros.status, 1) << zeros.err;
  EXPECT_TRUE(has(zeros.err, "zeros.dvsw") && has(zeros.err, "magic number 'DVSW'")) << zeros.err;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dvs::tools::testing
