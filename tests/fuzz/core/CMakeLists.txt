# One libFuzzer target per text parser of dvs_core (sensor logs, calibration files, camera paths,
# lens profiles, dvs_train's gyro-corruption spec).
foreach(parser sensors_phone sensors_gcsv sensors_plain_csv sensors_paper sensors_flo
               recording_calibration smoothing_camera_path lens_profile training_gyro_corruption
               sensors_gpmf)
  dvs_add_fuzzer(${parser} SOURCES fuzz_${parser}.cpp LIBS dvs_core)
endforeach()
# The training flow cache's reader (core::training, a binary format of its own).
dvs_add_fuzzer(train_flow_cache SOURCES fuzz_train_flow_cache.cpp LIBS dvs_core)
