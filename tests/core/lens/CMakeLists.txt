dvs_add_test(core_lens_tests
  SOURCES
    lens_model_test.cpp
    lens_profile_test.cpp
    lens_mesh_test.cpp
    fixed_lens_test.cpp
    lens_crop_margin_test.cpp
  LIBS dvs_core
  LABELS core)
target_include_directories(core_lens_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../sensors)
