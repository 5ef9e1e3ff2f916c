add_subdirectory(core)
if(DVS_WITH_OPENCV)
  add_subdirectory(video)
endif()
