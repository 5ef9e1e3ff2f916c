#include "dvs/video/run_pipeline.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "dvs/core/io/output_file.hpp"
#include "dvs/video/flow_features.hpp"
#include "dvs/video/pipeline/decoder_stage.hpp"
#include "dvs/video/pipeline/encoder_stage.hpp"
#include "dvs/video/pipeline/render_stage.hpp"
#include "dvs/video/pipeline/side_outputs.hpp"
#include "dvs/video/pipeline/stabilize_stage.hpp"
#include "dvs/video/pipeline/worker.hpp"
#include "dvs/video/run_queue.hpp"
#include "image_codec.hpp"

namespace dvs::video {

namespace {

using pipeline::Clock;
using pipeline::since;

// The last frame + 1 of the run, after checking what the log must hold.
long checked_last_frame(const core::SensorLog& log, const RunOptions& options) {
  if (!log.intrinsics) {
    throw std::invalid_argument(log.source + ": the sensor log has no intrinsics");
  }
  if (log.gyro.size() < 2) {
    throw std::invalid_argument(log.source + ": the sensor log holds fewer than 2 gyro samples");
  }
  if (options.first_frame < 0 || options.first_frame >= static_cast<long>(log.frames.size())) {
    throw std::invalid_argument(log.source + ": no frame timing for frame " +
                                std::to_string(options.first_frame));
  }
  return options.frame_count < 0 ? static_cast<long>(log.frames.size())
                                 : std::min<long>(static_cast<long>(log.frames.size()),
                                                  options.first_frame + options.frame_count);
}

// Every output: not an input, not another output, creatable, allowed to replace what is there.
// All of it before a frame is decoded.
void check_outputs(const VideoSource& input, const std::filesystem::path& output,
                   const RunOptions& options) {
  std::vector<core::NamedPath> ins;
  for (const auto& f : input.files()) {
    ins.push_back({input.is_images() ? "input image" : "input video", f});
  }
  const std::vector<core::NamedPath> outs{{"output", output},
                                          {"--side-by-side output", options.side_by_side},
                                          {"--path-csv output", options.path_csv},
                                          {"--plot output", options.plot_png}};
  core::check_distinct_files(ins, outs);
  for (const core::NamedPath& o : outs) {
    if (!o.path.empty()) {
      core::check_output_target(o.path, options.encode.overwrite);
    }
  }
  if (!options.plot_png.empty() && !is_png_path(options.plot_png)) {
    throw VideoError(options.plot_png.string() + ": unknown image format for the extension '" +
                     options.plot_png.extension().string() + "' (use .png)");
  }
}

RunResult result_named(const core::online::VirtualPosePredictor& predictor) {
  RunResult r;
  r.predictor = predictor.name();
  return r;
}

ReadOptions read_options(const RunOptions& options) {
  const std::string& forced = options.encode.pix_fmt;
  ReadOptions ro;
  ro.layout = PixelLayout::kI420;
  ro.keep_depth = options.keep_depth && forced != "yuv420p" && options.encode.codec != Codec::kMp4v;
  ro.decoder_threads = options.threaded ? 1 : 0;  // the pipeline's own decode thread
  return ro;
}

// dvs_run's stages, in the order a frame goes through them: decoder -> stabilize (flow, online
// stabilizer, sensor feed) -> renderer -> encoder (with the side-by-side video); the path CSV and
// plot at the end. Threaded, the decoder, renderer and encoder each run on a thread of their own
// behind a bounded queue and the stabilize stage on the caller's; otherwise all in turn on it.
class RunPipeline {
 public:
  RunPipeline(const VideoSource& input, const core::SensorLog& log,
              const std::filesystem::path& output,
              std::unique_ptr<core::online::VirtualPosePredictor> predictor,
              const RunOptions& options, Clock::time_point start, long last_frame);
  RunResult run();

 private:
  // A frame out of the stabilize stage: to the render thread, or rendered and encoded here.
  void hand_on(pipeline::MeshedFrame&& job, BoundedQueue<pipeline::MeshedFrame>& to_render);

  const VideoSource& input_;
  const core::SensorLog& log_;
  const RunOptions& options_;
  Clock::time_point start_;
  long last_frame_;
  RunResult result_;
  VideoReader reader_;
  cv::Size size_;
  double fps_;
  bool deep_in_;
  pipeline::StabilizeStage stabilize_;
  EncodeOptions encode_;
  VideoWriter writer_;
  pipeline::SideBySideOutput side_by_side_;
  pipeline::PathOutputs paths_;
  // Rendered frames go back to the renderer once encoded; decoded frames go back to the decoder's
  // own pool when their last I420Planes lets go (once rendered, or encoded for the side by side).
  FramePool free_outputs_{6};
  pipeline::DecoderStage decoder_;
  pipeline::RenderStage render_;
  pipeline::EncoderStage encoder_;
  long done_ = 0;
  Clock::time_point last_progress_;
};

RunPipeline::RunPipeline(const VideoSource& input, const core::SensorLog& log,
                         const std::filesystem::path& output,
                         std::unique_ptr<core::online::VirtualPosePredictor> predictor,
                         const RunOptions& options, Clock::time_point start, long last_frame)
    : input_(input),
      log_(log),
      options_(options),
      start_(start),
      last_frame_(last_frame),
      result_(result_named(*predictor)),
      reader_(input, read_options(options)),
      size_(reader_.info().width, reader_.info().height),
      fps_(reader_.info().fps > 0.0 ? reader_.info().fps : 30.0),
      deep_in_(reader_.sample_bits() > 8),
      stabilize_(log, options, size_, luma_format_of(reader_), std::move(predictor), result_),
      encode_(pipeline::encode_options(input, log, options, deep_in_, last_frame)),
      writer_(output, size_, fps_, encode_),
      side_by_side_(options.side_by_side, size_, fps_, encode_,
                    encode_.pix_fmt == "yuv420p10le" && !deep_in_),
      paths_(options.path_csv, options.plot_png, options.encode.overwrite),
      decoder_(reader_, options.first_frame, last_frame, options.frame_count < 0,
               result_.stages.decode),
      render_(size_, options.mesh_rows, options.mesh_cols,
              {.full_range = reader_.info().full_range,
               .deep_in = deep_in_,
               .deep_out = encode_.pix_fmt == "yuv420p10le",
               .keep_input = side_by_side_.enabled()},
              free_outputs_, result_.stages.render),
      encoder_(writer_, side_by_side_, free_outputs_, result_.stages.encode),
      last_progress_(Clock::now()) {
  result_.fourcc = writer_.fourcc();
  result_.pix_fmt = writer_.pix_fmt();
  result_.copied_streams = writer_.copied_streams();
  result_.notes = writer_.notes();
}

void RunPipeline::hand_on(pipeline::MeshedFrame&& job,
                          BoundedQueue<pipeline::MeshedFrame>& to_render) {
  if (options_.threaded) {
    if (!to_render.push(std::move(job)))
      throw VideoError("the render or encode thread stopped");  // its error is rethrown
  } else {
    pipeline::RenderedFrame e = render_.render(job);
    encoder_.encode(e);
  }
  ++done_;
  if (options_.progress && since(last_progress_) > 0.5) {
    last_progress_ = Clock::now();
    options_.progress(done_, last_frame_ - options_.first_frame, since(start_));
  }
}

RunResult RunPipeline::run() {
  BoundedQueue<pipeline::DecodedFrame> decoded(4);
  BoundedQueue<pipeline::MeshedFrame> to_render(3);
  BoundedQueue<pipeline::RenderedFrame> to_encode(3);
  std::optional<pipeline::Worker> decoder;
  std::optional<pipeline::Worker> renderer;
  std::optional<pipeline::Worker> encoder;
  if (options_.threaded) {
    decoder.emplace([&] { decoder_.run(decoded); });
    renderer.emplace([&] { render_.run(to_render, to_encode); });
    encoder.emplace([&] { encoder_.run(to_encode, to_render); });
  }
  const pipeline::StabilizeStage::Sink sink = [&](pipeline::MeshedFrame&& job) {
    hand_on(std::move(job), to_render);
  };
  try {
    // Without threads, frames are read one at a time on this thread (no queue to fill).
    while (auto f = options_.threaded ? decoded.pop() : decoder_.next()) {
      stabilize_.push(std::move(*f), sink);
    }
    if (decoder)
      decoder->join();  // rethrows a decode error
    stabilize_.finish(sink);
  } catch (...) {
    decoded.close();
    to_render.close();
    to_encode.close();
    // A worker's own error is the cause: rethrow it rather than the symptom seen here.
    if (encoder)
      encoder->join();
    if (renderer)
      renderer->join();
    if (decoder)
      decoder->join();
    throw;  // the writers' destructors remove their temporary files
  }
  to_render.close();
  if (decoder)
    decoder->join();
  if (renderer)
    renderer->join();
  if (encoder)
    encoder->join();
  decoder_.check_frame_count(input_, log_.frames.size());
  result_.frames = done_;
  // Side files are complete in memory before the first rename; then every output is renamed.
  paths_.write(result_, options_.first_frame);
  writer_.close();
  side_by_side_.close();
  paths_.commit();
  result_.seconds = since(start_);
  return std::move(result_);
}

}  // namespace

core::Intrinsics scale_intrinsics(const core::Intrinsics& k, int w, int h) {
  if (k.width == w && k.height == h) {
    return k;
  }
  const double sx = static_cast<double>(w) / k.width;
  const double sy = static_cast<double>(h) / k.height;
  return {k.fx * sx, k.fy * sy, k.cx * sx, k.cy * sy, w, h};
}

RunResult run_stabilizer(const VideoSource& input, const core::SensorLog& log,
                         const std::filesystem::path& output,
                         std::unique_ptr<core::online::VirtualPosePredictor> predictor,
                         const RunOptions& options) {
  const auto start = Clock::now();
  const long last_frame = checked_last_frame(log, options);
  check_outputs(input, output, options);
  RunPipeline pipeline(input, log, output, std::move(predictor), options, start, last_frame);
  return pipeline.run();
}

}  // namespace dvs::video
