# libdvs_tool_cli: the command-line conventions every tool shares (CLI11 underneath): --help,
# --version, --config FILE, --opt=value, range-checked numbers, exit status 2 on usage errors,
# -y / -n over dvs_core's output rules. No OpenCV: dvs_sysinfo and dvs_capture_example use it in
# the bare-board and cross builds. Not installed: the tools link it statically.
add_library(dvs_tool_cli STATIC src/cli.cpp)
target_include_directories(dvs_tool_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dvs_tool_cli PUBLIC dvs::cli11 dvs_engine dvs_core PRIVATE dvs_warnings)
