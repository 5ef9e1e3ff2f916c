target_sources(dvs_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/pose_path.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/baselines.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/camera_path_csv.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/path_quality.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/crop_limit.cpp
)
