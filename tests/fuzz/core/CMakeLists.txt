# One libFuzzer target per text parser of dvs_core (sensor logs, calibration files, camera paths,
# lens profiles).
foreach(parser sensors_phone sensors_gcsv sensors_plain_csv sensors_paper sensors_flo
               recording_calibration smoothing_camera_path lens_profile)
  dvs_add_fuzzer(${parser} SOURCES fuzz_${parser}.cpp LIBS dvs_core)
endforeach()
