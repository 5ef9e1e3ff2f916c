add_executable(dvs_run main.cpp options.cpp)
target_link_libraries(dvs_run PRIVATE dvs_video dvs_tool_cli dvs_warnings)
# The bundled weights: weights/dvs_default.dvsw (or the only .dvsw there) when it exists.
target_compile_definitions(dvs_run PRIVATE DVS_WEIGHTS_DIR="${PROJECT_SOURCE_DIR}/weights")
