target_sources(dvs_core PRIVATE
  gravity_estimator.cpp
  horizon_lock.cpp
)
