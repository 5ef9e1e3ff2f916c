# Needs no OpenCV: listed in DVS_TOOLS_WITHOUT_OPENCV.
add_executable(dvs_capture_example main.cpp)
target_link_libraries(dvs_capture_example PRIVATE dvs_core dvs_tool_cli dvs_warnings)
