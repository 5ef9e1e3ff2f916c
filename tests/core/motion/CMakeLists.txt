dvs_add_test(core_motion_tests
  SOURCES
    quat_interpolation_test.cpp
    gyro_integration_test.cpp
    pose_queue_test.cpp
    pose_history_test.cpp
    fixed_integration_test.cpp
    gyro_physics_test.cpp
  LIBS dvs_core
  LABELS core)
