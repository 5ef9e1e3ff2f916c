target_sources(dvs_core PRIVATE
  quat4.cpp
  losses.cpp
)
