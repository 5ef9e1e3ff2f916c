add_executable(dvs_eval main.cpp report.cpp)
target_link_libraries(dvs_eval PRIVATE dvs_video dvs_warnings)
