# libdvs_video: the OpenCV layer (decode/encode, optical flow, rendering, metrics, plots).
add_library(dvs_video STATIC
  src/video_probe.cpp
)
target_include_directories(dvs_video PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dvs_video PUBLIC dvs_core ${OpenCV_LIBS} PRIVATE dvs_warnings)
target_include_directories(dvs_video SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
