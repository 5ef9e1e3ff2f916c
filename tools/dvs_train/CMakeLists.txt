# The data loaders (paper folders, phone capture, .gcsv with or without video, the flow cache):
# a library of their own so that tests/video can check them against dvs_run's flow path.
add_library(dvs_train_data STATIC data_sources.cpp flow_cache.cpp video_flows.cpp)
target_include_directories(dvs_train_data PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dvs_train_data PUBLIC dvs_core dvs_video PRIVATE dvs_warnings)

add_executable(dvs_train main.cpp options.cpp evaluate.cpp loss_plot.cpp)
target_link_libraries(dvs_train PRIVATE dvs_train_data dvs_core dvs_video dvs_tool_cli
                                        ${OpenCV_LIBS} dvs_warnings)
target_include_directories(dvs_train SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
