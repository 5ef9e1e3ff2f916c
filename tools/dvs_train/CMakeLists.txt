add_executable(dvs_train main.cpp data_sources.cpp evaluate.cpp flow_cache.cpp loss_plot.cpp)
target_link_libraries(dvs_train PRIVATE dvs_core ${OpenCV_LIBS} dvs_warnings)
target_include_directories(dvs_train SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
