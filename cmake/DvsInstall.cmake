# Install rules: the three libraries with their headers, the tools (tools/CMakeLists.txt), the
# default weights in share/dvs/, a CMake package (find_package(dvs): dvs::engine, dvs::core,
# dvs::video) and a pkg-config file (dvs.pc). Included by the top CMakeLists.txt when DVS_INSTALL.
include(CMakePackageConfigHelpers)

set(DVS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/dvs)
set(DVS_INSTALL_WEIGHTS_DIR ${CMAKE_INSTALL_DATADIR}/dvs)

set(_dvs_libs dvs_xsimd dvs_engine dvs_core)
set(_dvs_include_dirs ${PROJECT_SOURCE_DIR}/engine/include ${PROJECT_SOURCE_DIR}/stabilizer/core/include)
if(DVS_WITH_OPENCV)
  list(APPEND _dvs_libs dvs_video)
  list(APPEND _dvs_include_dirs ${PROJECT_SOURCE_DIR}/stabilizer/video/include)
endif()
install(TARGETS ${_dvs_libs} EXPORT dvsTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir IN LISTS _dvs_include_dirs)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
endforeach()
# Headers generated at configure time (the version header) live in DVS_GENERATED_INCLUDE_DIR,
# a build-tree folder laid out like include/ (dvs/...), when the build makes one.
if(DEFINED DVS_GENERATED_INCLUDE_DIR AND EXISTS ${DVS_GENERATED_INCLUDE_DIR})
  install(DIRECTORY ${DVS_GENERATED_INCLUDE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()

install(FILES ${PROJECT_SOURCE_DIR}/weights/dvs_default.dvsw DESTINATION ${DVS_INSTALL_WEIGHTS_DIR})

list(JOIN DVS_OPENCV_COMPONENTS " " DVS_OPENCV_COMPONENTS_TEXT)
list(JOIN DVS_LIBAV_MODULES " " DVS_LIBAV_MODULES_TEXT)
install(EXPORT dvsTargets NAMESPACE dvs:: DESTINATION ${DVS_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/dvsConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/package/dvsConfig.cmake
                              INSTALL_DESTINATION ${DVS_INSTALL_CMAKEDIR}
                              PATH_VARS DVS_INSTALL_WEIGHTS_DIR CMAKE_INSTALL_INCLUDEDIR)
# 0.x: a minor version may break the API, so only the same major.minor is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/dvsConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/package/dvsConfig.cmake
              ${PROJECT_BINARY_DIR}/package/dvsConfigVersion.cmake
        DESTINATION ${DVS_INSTALL_CMAKEDIR})

# dvs.pc: relocatable (prefix from ${pcfiledir}). With static libraries every dependency is a
# public requirement, since the user's link line must carry them; with shared ones FFmpeg stays
# private to libdvs_video.
file(RELATIVE_PATH DVS_PC_PREFIX_FROM_PCFILEDIR
     /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
string(REGEX REPLACE "/$" "" DVS_PC_PREFIX_FROM_PCFILEDIR "${DVS_PC_PREFIX_FROM_PCFILEDIR}")
set(_dvs_pc_requires eigen3)
set(_dvs_pc_requires_private "")
set(DVS_PC_LIBS "-ldvs_core -ldvs_engine")
if(DVS_XSIMD_FROM_PACKAGE)
  list(APPEND _dvs_pc_requires xsimd)
endif()
if(DVS_WITH_OPENCV)
  set(DVS_PC_LIBS "-ldvs_video ${DVS_PC_LIBS}")
  list(APPEND _dvs_pc_requires opencv4)
  set(_dvs_pc_libav "")
  foreach(module IN LISTS DVS_LIBAV_MODULES)  # libavformat>=59 -> libavformat >= 59
    string(REPLACE ">=" " >= " module "${module}")
    list(APPEND _dvs_pc_libav "${module}")
  endforeach()
  if(DVS_BUILD_SHARED)
    list(APPEND _dvs_pc_requires_private ${_dvs_pc_libav})
  else()
    list(APPEND _dvs_pc_requires ${_dvs_pc_libav})
  endif()
endif()
list(JOIN _dvs_pc_requires ", " DVS_PC_REQUIRES)
list(JOIN _dvs_pc_requires_private ", " DVS_PC_REQUIRES_PRIVATE)
configure_file(${PROJECT_SOURCE_DIR}/cmake/dvs.pc.in ${PROJECT_BINARY_DIR}/package/dvs.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/package/dvs.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
