# dvs_train's flow-cache reader (a binary format of its own). Its source needs only dvs_engine,
# so it is compiled here directly: the fuzz build has no OpenCV, and so no dvs_train_data.
dvs_add_fuzzer(train_flow_cache
  SOURCES fuzz_train_flow_cache.cpp ${PROJECT_SOURCE_DIR}/tools/dvs_train/flow_cache.cpp
  LIBS dvs_engine)
target_include_directories(fuzz_train_flow_cache PRIVATE ${PROJECT_SOURCE_DIR}/tools/dvs_train)
