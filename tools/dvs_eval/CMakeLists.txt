add_executable(dvs_eval main.cpp options.cpp report.cpp)
target_link_libraries(dvs_eval PRIVATE dvs_video dvs_tool_cli dvs::json dvs_warnings)
