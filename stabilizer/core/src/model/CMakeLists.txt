target_sources(dvs_core PRIVATE
  stab_model.cpp
)
