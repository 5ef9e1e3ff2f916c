add_executable(dvs_sync main.cpp options.cpp)
target_link_libraries(dvs_sync PRIVATE dvs_video dvs_core dvs_tool_cli dvs_warnings)
