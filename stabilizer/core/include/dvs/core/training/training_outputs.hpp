#pragma once

#include <string>
#include <vector>

#include "dvs/core/io/output_file.hpp"

// The files a training run writes, checked before any work by dvs/core/io/output_file.hpp's
// rules: none may be a file the run reads or another output, and an existing one is replaced
// only as the policy allows.
namespace dvs::core::training {

struct TrainingOutputs {
  std::string weights, log, plot,
      checkpoint;  // the checkpoint's Adam moments go to CHECKPOINT.adam
  Overwrite policy = Overwrite::kRefuse;
  // The checkpoint a resumed run continues (empty: a fresh run). A resumed run continues its log
  // and plot; when it also writes that checkpoint it continues that run: it replaces the
  // checkpoint, its .adam and (unless the policy is kNever) the weights.
  std::string resume;
};

// Throws OutputRefused (see output_file.hpp) naming the output and the input or output it would
// replace. `inputs` are what the run reads; a folder stands for the files directly in it (a paper
// folder's logs, a phone capture's). Returns the policy to write the weights with.
Overwrite check_training_outputs(const TrainingOutputs& outputs,
                                 const std::vector<NamedPath>& inputs);

}  // namespace dvs::core::training
