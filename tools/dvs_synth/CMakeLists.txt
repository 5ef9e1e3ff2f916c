add_executable(dvs_synth main.cpp options.cpp)
target_link_libraries(dvs_synth PRIVATE dvs_video dvs_tool_cli dvs::json
                                        dvs_warnings)
# The committed fixture photograph is the default scene when --scene is not given.
target_compile_definitions(dvs_synth PRIVATE
  DVS_DEFAULT_SCENE="${PROJECT_SOURCE_DIR}/tests/data/video/scene_800x600.jpg")
