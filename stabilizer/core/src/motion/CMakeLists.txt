target_sources(dvs_core PRIVATE
  gyro_integration.cpp
  orientation_track.cpp
  pose_queue.cpp
  pose_history.cpp
)
