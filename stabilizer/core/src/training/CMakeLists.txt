target_sources(dvs_core PRIVATE
  sequence.cpp
  trainer.cpp
  synthetic.cpp
  resumable_adam.cpp
  gyro_corruption.cpp
  flow_cache.cpp
  evaluate.cpp
  training_plan.cpp
  training_run.cpp
  training_sequence.cpp
  training_outputs.cpp
)
