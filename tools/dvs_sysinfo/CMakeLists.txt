add_executable(dvs_sysinfo main.cpp)
target_link_libraries(dvs_sysinfo PRIVATE dvs_engine dvs_tool_cli dvs_warnings)
