target_sources(dvs_core PRIVATE
  quat_interpolation.cpp
)
