# libdvs_video: the video layer. Decode/encode/mux through FFmpeg's libraries (libavformat,
# libavcodec, libswscale, libavutil); optical flow, rendering, metrics and plots through OpenCV.
add_library(dvs_video ${DVS_LIBRARY_TYPE}
  src/io/av_util.cpp
  src/io/decoder_frame_pool.cpp
  src/io/image_codec.cpp
  src/io/video_probe.cpp
  src/io/video_timestamps.cpp
  src/io/video_reader.cpp
  src/io/bgr_converter.cpp
  src/io/frame_planes.cpp
  src/io/encoder_choice.cpp
  src/io/video_writer.cpp
  src/io/source_copy.cpp
  src/flow/optical_flow.cpp
  src/flow/flow_features.cpp
  src/flow/coarse_flow_input.cpp
  src/flow/flow_luma.cpp
  src/render/mesh_render.cpp
  src/render/i420_planes.cpp
  src/render/i420_render.cpp
  src/metrics/homography_metrics.cpp
  src/sync/frame_matcher.cpp
  src/metrics/video_metrics.cpp
  src/metrics/path_metrics.cpp
  src/metrics/path_plot.cpp
  src/gyro_stabilize.cpp
  src/synth/motion_profile.cpp
  src/synth/synth_clip.cpp
  src/run_pipeline.cpp
  src/pipeline/decoder_stage.cpp
  src/pipeline/online_options.cpp
  src/pipeline/sensor_feed.cpp
  src/pipeline/stabilize_stage.cpp
  src/pipeline/render_stage.cpp
  src/pipeline/encoder_stage.cpp
  src/pipeline/side_by_side_output.cpp
  src/pipeline/path_outputs.cpp
  src/sync/run_time_sync.cpp
  src/io/video_recording.cpp
  src/metrics/image_motion.cpp
  src/sync/recording_sync.cpp
  src/io/lens_options.cpp
  src/render/warp_reference.cpp
  src/telemetry/gpmf_demux.cpp
  src/telemetry/gpmf_reader.cpp
  src/telemetry/embedded_readers.cpp
  src/training/loss_plot.cpp
  src/training/training_data.cpp
  src/training/video_flows.cpp
)
# The plane warp: one kernel per instruction set beside its reference. No level may fuse the
# coordinate's multiply and add, or its bits would differ from the reference's.
dvs_add_simd_kernels(dvs_video src/render/warp.kernel.cpp OPTIONS -ffp-contract=off)
set_source_files_properties(src/render/warp_reference.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
dvs_library(dvs_video video)
target_include_directories(dvs_video PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The private headers are named from src/, by area ("io/av_util.hpp").
target_include_directories(dvs_video PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# FFmpeg is private: a static dvs_video still names it (as $<LINK_ONLY:PkgConfig::DVS_LIBAV>),
# which is why dvsConfig.cmake recreates that target.
target_link_libraries(dvs_video PUBLIC dvs_core ${OpenCV_LIBS}
                                PRIVATE PkgConfig::DVS_LIBAV $<BUILD_INTERFACE:dvs_warnings>)
target_include_directories(dvs_video SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
