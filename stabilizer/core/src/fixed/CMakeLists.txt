# The fixed-point rotation pipeline (namespace dvs::core::fx): Q2.30 quaternions, gyro
# integration, the integer lens and the Q20.12 mesh, integer-only; fixed_convert.cpp is the one
# bridge to and from floating point (the tests, the online stabilizer's set-up).
set(dvs_core_integer_only
  ${CMAKE_CURRENT_SOURCE_DIR}/fixed_quat.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/fixed_gyro_integration.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/fixed_lens.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/fixed_mesh.cpp
)
target_sources(dvs_core PRIVATE ${dvs_core_integer_only} fixed_convert.cpp)
# On aarch64 the integer-only sources compile with -mgeneral-regs-only, so any floating point
# in them fails the build.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set_source_files_properties(${dvs_core_integer_only} TARGET_DIRECTORY dvs_core
                              PROPERTIES COMPILE_OPTIONS -mgeneral-regs-only)
endif()
