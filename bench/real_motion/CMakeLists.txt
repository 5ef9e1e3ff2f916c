# The real-motion evaluation (issue 13): dvs_path_sweep, the path-level half; the scripts beside
# it render the data and run the image-level half.
add_executable(dvs_path_sweep path_sweep.cpp sweep_methods.cpp curve_plot.cpp split_check.cpp
                              fov_curve.cpp)
target_include_directories(dvs_path_sweep SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(dvs_path_sweep PRIVATE dvs_tool_cli dvs_core dvs_video dvs_json ${OpenCV_LIBS}
                                             dvs_warnings)
add_executable(dvs_render_path render_path.cpp sweep_methods.cpp)
target_include_directories(dvs_render_path SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(dvs_render_path PRIVATE dvs_tool_cli dvs_core dvs_video ${OpenCV_LIBS}
                                              dvs_warnings)
add_executable(dvs_limit_diagnosis limit_diagnosis.cpp)
target_include_directories(dvs_limit_diagnosis SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(dvs_limit_diagnosis PRIVATE dvs_tool_cli dvs_core dvs_video ${OpenCV_LIBS}
                                                  dvs_warnings)
# The harness's own rules (tests/bench/): a recording in one split only; every method scored at
# the kept FOV asked for.
if(DVS_BUILD_TESTS)
  dvs_add_test(bench_real_motion_tests
    SOURCES ${PROJECT_SOURCE_DIR}/tests/bench/real_motion_split_test.cpp
            ${PROJECT_SOURCE_DIR}/tests/bench/real_motion_crop_test.cpp split_check.cpp
            fov_curve.cpp sweep_methods.cpp
    LIBS dvs_json dvs_core dvs_video
    LABELS bench)
  target_include_directories(bench_real_motion_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(bench_real_motion_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
