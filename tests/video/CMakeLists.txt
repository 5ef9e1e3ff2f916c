dvs_add_test(video_probe_tests
  SOURCES video_probe_test.cpp
  LIBS dvs_video
  LABELS video)

dvs_add_test(video_layer_tests
  SOURCES video_io_test.cpp mesh_render_test.cpp optical_flow_test.cpp flow_luma_test.cpp
          coarse_flow_input_test.cpp
          i420_render_test.cpp plane_warp_test.cpp
          homography_metrics_test.cpp path_metrics_test.cpp
  LIBS dvs_video
  LABELS video)

# Video I/O through FFmpeg's libraries (clips made with them at test time: av_test_clip.hpp) and
# the never-lose-a-file rules (same-file refusals, policy, signals, full disk).
dvs_add_test(video_av_io_tests
  SOURCES av_io_test.cpp video_writer_full_disk_test.cpp decoder_frame_pool_test.cpp image_codec_test.cpp
  LIBS dvs_video PkgConfig::DVS_LIBAV
  LABELS video)
# decoder_frame_pool_test.cpp and image_codec_test.cpp test private parts of dvs_video against
# FFmpeg's own buffers and OpenCV's image codecs.
target_include_directories(video_av_io_tests PRIVATE ${PROJECT_SOURCE_DIR}/stabilizer/video/src
                                                 ${PROJECT_SOURCE_DIR}/stabilizer/video/src/io)
if(TARGET dvs_run)
  dvs_add_test(video_dvs_run_output_tests
    SOURCES dvs_run_output_test.cpp
    LIBS dvs_video PkgConfig::DVS_LIBAV
    LABELS video)
  target_compile_definitions(video_dvs_run_output_tests PRIVATE DVS_RUN_EXE="$<TARGET_FILE:dvs_run>")
  add_dependencies(video_dvs_run_output_tests dvs_run)
endif()

# Generates small synthetic clips at run time (no video is committed), stabilizes them with the
# gyro baselines and checks that the metrics rank them as they must.
dvs_add_test(video_metrics_clip_tests
  SOURCES metrics_on_clips_test.cpp
  LIBS dvs_video
  LABELS video)

# The shipped default weights through dvs_run's loader and pipeline on the bundled phone sample,
# judged by the output's image motion.
dvs_add_test(video_bundled_weights_tests
  SOURCES bundled_weights_video_test.cpp
  LIBS dvs_video PkgConfig::DVS_LIBAV
  LABELS video)

# dvs_run's pipeline end to end on 320x180 synthetic clips made at test time.
dvs_add_test(video_run_tests
  SOURCES run_pipeline_test.cpp
  LIBS dvs_video PkgConfig::DVS_LIBAV
  LABELS video)

# dvs_synth's parallax (translation + near board) and the pixel-centre convention shared by the
# synthetic camera, the core mesh and the MeshRenderer.
dvs_add_test(video_synth_tests
  SOURCES synth_parallax_test.cpp pixel_convention_test.cpp
  LIBS dvs_video
  LABELS video)
if(TARGET dvs_synth)
  target_compile_definitions(video_synth_tests PRIVATE DVS_SYNTH_EXE="$<TARGET_FILE:dvs_synth>")
  add_dependencies(video_synth_tests dvs_synth)
endif()

# Training data (video::training): flows from decoded videos against dvs_run's pipeline, the
# flow cache of videos, frame counts.
dvs_add_test(video_train_flow_tests
  SOURCES train_flow_test.cpp
  LIBS dvs_video
  LABELS video)

# The conventions against tests/data/oracle-clip, a clip rendered outside dvs with a real gyro
# recording: the true path is recovered and stabilizing lowers the measured image motion.
dvs_add_test(video_oracle_tests
  SOURCES oracle_clip_test.cpp rotation_flow_oracle_test.cpp
  LIBS dvs_video
  LABELS video)

# Lens models against OpenCV's, dvs_synth through a lens, a fisheye clip stabilized through its
# lens vs assuming a pinhole.
dvs_add_test(video_lens_tests
  SOURCES lens_video_test.cpp
  LIBS dvs_video
  LABELS video)

# GoPro's embedded gyro (GPMF) on the three real camera files of tests/data/gopro-gpmf.
dvs_add_test(video_gopro_gpmf_tests
  SOURCES gopro_gpmf_test.cpp
  LIBS dvs_video
  LABELS video)
if(TARGET dvs_run)
  # dvs_run on them: frames kept, output no shakier than the camera's file (~60 s).
  dvs_add_test(video_gopro_run_tests
    SOURCES gopro_run_test.cpp
    LIBS dvs_video
    LABELS video)
  target_compile_definitions(video_gopro_run_tests PRIVATE DVS_RUN_EXE="$<TARGET_FILE:dvs_run>")
  add_dependencies(video_gopro_run_tests dvs_run)
endif()
