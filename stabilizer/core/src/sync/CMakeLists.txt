target_sources(dvs_core PRIVATE
  time_sync.cpp
)
