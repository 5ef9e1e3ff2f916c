target_sources(dvs_core PRIVATE
  lens_model.cpp
  lens_plausibility.cpp
  lens_profile.cpp
)
