#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/core/model/stab_model.hpp"
#include "dvs/core/training/training_plan.hpp"

// dvs_train's command line.
namespace dvs::train_tool {

struct Args {
  std::vector<std::string> paper, phone, gcsv;
  std::vector<std::string> gcsv_video;  // one per --gcsv; empty: the video beside it, if any
  std::map<std::string, std::string> calibration;  // data path -> its --calibration
  std::string last_data;
  std::optional<double> focal_px;
  std::string flow_preset = "ultrafast";
  int flow_width = 480;
  double gcsv_fps = 30.0;
  int synthetic = 0;
  int flow_w = 120, flow_h = 68;
  bool sensor_only = false;
  std::string flow_input = "raw";  // model::FlowInputKind's name: raw | residual
  std::string gaussian_base;       // --gaussian-base SIGMA_MS,LOOKAHEAD_MS; empty: none
  std::vector<int> lstm_hidden{512, 512};
  int fc_hidden = 256, code = 64;
  // Real poses in the network's input: past_real·Δ of history, future_real·Δ of look-ahead.
  int past_real = core::HistoryParams{}.past_real, future_real = core::HistoryParams{}.future_real;
  // The schedule, the loss weights, the optimizer and the seed (--stages ... --seed, --stride,
  // --threads, --perturb-deg).
  core::training::TrainingPlan plan;
  std::string out = "dvs_weights.dvsw", log, plot, checkpoint, resume,
              flow_cache = ".dvs_flow_cache";
  int checkpoint_every = 50;
  std::string evaluate;
  std::optional<double> soft_threshold;
  long max_updates = -1;
  core::Overwrite overwrite = core::Overwrite::kRefuse;  // -y / -n
  std::vector<std::string> config_files;                 // inputs too
  std::set<std::string> given;  // the options named on the command line (or the config file)
};

// Fills `a` from the command line; the exit status when the program must stop (--help,
// --version: 0; a usage error: 2, printed).
std::optional<int> parse_args(int argc, char** argv, Args& a);

// --gaussian-base's "SIGMA_MS,LOOKAHEAD_MS"; throws tools::UsageError naming the option.
core::model::ModelOptions::GaussianBase parse_gaussian_base(const std::string& text);

}  // namespace dvs::train_tool
