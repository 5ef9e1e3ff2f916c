target_sources(dvs_core PRIVATE
  warp_mesh.cpp
)
