# The installed package as an outside project sees it (package_test.cmake), and dvs embedded with
# add_subdirectory (subproject/). Both need the host toolchain to build and run what they make,
# and plain flags: a sanitizer or libFuzzer build's libraries need runtime flags a consumer does
# not have, and a cross build's programs do not run here.
if(CMAKE_CROSSCOMPILING OR DVS_SANITIZE OR DVS_FUZZ)
  message(STATUS "dvs: package tests skipped (cross, sanitizer or fuzz build)")
  return()
endif()

if(DVS_INSTALL)
  add_test(NAME package_install_consumer
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DGENERATOR=${CMAKE_GENERATOR} -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
                   -DCXX=${CMAKE_CXX_COMPILER} -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                   -DWITH_VIDEO=${DVS_WITH_OPENCV} -DSHARED=${DVS_BUILD_SHARED}
                   -DINSTALLED_WEIGHTS_DIR=${CMAKE_INSTALL_FULL_DATADIR}/dvs
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package_test.cmake)
  set_tests_properties(package_install_consumer PROPERTIES LABELS package TIMEOUT 300
                       ENVIRONMENT_MODIFICATION "DVS_WEIGHTS=unset:")
endif()

add_test(NAME package_add_subdirectory
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DGENERATOR=${CMAKE_GENERATOR}
                 -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM} -DCXX=${CMAKE_CXX_COMPILER}
                 -DWITH_VIDEO=${DVS_WITH_OPENCV}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/subproject_test.cmake)
set_tests_properties(package_add_subdirectory PROPERTIES LABELS package TIMEOUT 120)
