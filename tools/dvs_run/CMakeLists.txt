add_executable(dvs_run main.cpp options.cpp)
target_link_libraries(dvs_run PRIVATE dvs_video dvs_tool_cli dvs_warnings)
# The weights are found at run time (dvs::core::model::find_default_weights), not compiled in.
