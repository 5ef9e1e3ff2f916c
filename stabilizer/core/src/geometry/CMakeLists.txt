target_sources(dvs_core PRIVATE
  quat_interpolation.cpp
  fixed_quat.cpp
  fixed_convert.cpp
)
# Integer-only sources of the fixed-point path (geometry, motion, mesh, lens): on aarch64 they are
# compiled with -mgeneral-regs-only, so any floating point in them fails the build.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set_source_files_properties(
    ${CMAKE_CURRENT_SOURCE_DIR}/fixed_quat.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/../motion/fixed_gyro_integration.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/../mesh/fixed_mesh.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/../lens/fixed_lens.cpp
    TARGET_DIRECTORY dvs_core
    PROPERTIES COMPILE_OPTIONS -mgeneral-regs-only)
endif()
