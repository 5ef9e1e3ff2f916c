add_executable(dvs_train main.cpp options.cpp)
target_link_libraries(dvs_train PRIVATE dvs_core dvs_video dvs_tool_cli dvs_warnings)
