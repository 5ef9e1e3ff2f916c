# Thin command-line fronts over the libraries.
add_executable(dvs_sysinfo dvs_sysinfo.cpp)
target_link_libraries(dvs_sysinfo PRIVATE dvs_engine dvs_warnings)
