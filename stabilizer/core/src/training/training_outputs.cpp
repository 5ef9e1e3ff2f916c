#include "dvs/core/training/training_outputs.hpp"

#include <filesystem>
#include <system_error>

namespace dvs::core::training {
namespace {

namespace fs = std::filesystem;

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  return fs::equivalent(a, b, ec) && !ec;
}

}  // namespace

Overwrite check_training_outputs(const TrainingOutputs& o, const std::vector<NamedPath>& inputs) {
  const bool continues_checkpoint = !o.resume.empty() && same_file(o.resume, o.checkpoint);
  // A run that continues its own checkpoint replaces its own weights unless -n forbids it.
  const Overwrite weights =
      continues_checkpoint && o.policy == Overwrite::kRefuse ? Overwrite::kYes : o.policy;
  std::vector<NamedPath> files;
  for (const NamedPath& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in.path, ec)) {
      for (const auto& entry : fs::directory_iterator(in.path, ec)) {
        if (entry.is_regular_file(ec)) {
          files.push_back({"file of the " + in.role + " folder", entry.path()});
        }
      }
    } else {
      files.push_back(in);
    }
  }
  if (!o.resume.empty() && !continues_checkpoint) {
    files.push_back({"--resume", o.resume});
    files.push_back({"--resume's Adam moments", o.resume + ".adam"});
  }
  const std::string adam = o.checkpoint + ".adam";
  check_distinct_files(files, {{"--out", o.weights},
                               {"--log", o.log},
                               {"--plot", o.plot},
                               {"--checkpoint", o.checkpoint},
                               {"--checkpoint's Adam moments", adam}});
  check_output_target(o.weights, weights);
  if (o.resume.empty()) {  // a resumed run continues its log and plot
    check_output_target(o.log, o.policy);
    check_output_target(o.plot, o.policy);
  }
  if (!continues_checkpoint) {
    check_output_target(o.checkpoint, o.policy);
    check_output_target(adam, o.policy);
  }
  return weights;
}

}  // namespace dvs::core::training
