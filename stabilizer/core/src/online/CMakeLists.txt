target_sources(dvs_core PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/virtual_pose_predictor.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/online_stabilizer.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/frame_coverage.cpp
)
