# Every third-party dependency, found once, exposed as dvs::<name> targets.
find_package(Threads REQUIRED)

# Debian's xsimd 8.1 package exports a target that links a library called `xtl` without finding
# it. Installing xtl-dev and finding xtl first gives that name a real (header-only) target. In a
# cross build the x86 package config would put the host's /usr/include on the target's include
# path, so there the headers are exposed through a directory that holds nothing but xsimd.
add_library(dvs_xsimd INTERFACE)
add_library(dvs::xsimd ALIAS dvs_xsimd)
if(CMAKE_CROSSCOMPILING)
  find_path(DVS_XSIMD_HEADER_ROOT xsimd/xsimd.hpp PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH
            REQUIRED)
  set(_dvs_xsimd_shim ${CMAKE_BINARY_DIR}/third_party_include)
  file(MAKE_DIRECTORY ${_dvs_xsimd_shim})
  file(CREATE_LINK ${DVS_XSIMD_HEADER_ROOT}/xsimd ${_dvs_xsimd_shim}/xsimd SYMBOLIC)
  # The shim lives in the build tree: an installed cross build leaves xsimd to its user.
  target_include_directories(dvs_xsimd SYSTEM INTERFACE $<BUILD_INTERFACE:${_dvs_xsimd_shim}>)
  set(DVS_XSIMD_FROM_PACKAGE OFF)
else()
  find_package(xtl REQUIRED)
  find_package(xsimd 8 REQUIRED)
  target_link_libraries(dvs_xsimd INTERFACE xsimd)
  set(DVS_XSIMD_FROM_PACKAGE ON)
endif()
set_target_properties(dvs_xsimd PROPERTIES EXPORT_NAME xsimd)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# The same lists are written into dvsConfig.cmake and dvs.pc (cmake/DvsInstall.cmake), so an
# installed dvs asks its user for exactly what it was built against.
set(DVS_OPENCV_COMPONENTS core imgproc imgcodecs videoio video calib3d features2d)
set(DVS_LIBAV_MODULES libavformat>=59 libavcodec>=59 libswscale>=6 libavutil>=57)
# The tools' command lines: CLI11 (Debian's libcli11-dev), header-only. As with xsimd, a cross
# build sees its headers through a folder that holds nothing else.
add_library(dvs_cli11 INTERFACE)
add_library(dvs::cli11 ALIAS dvs_cli11)
if(CMAKE_CROSSCOMPILING)
  find_path(DVS_CLI11_HEADER_ROOT CLI/CLI.hpp PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
  set(_dvs_cli11_shim ${CMAKE_BINARY_DIR}/third_party_include_cli11)
  file(MAKE_DIRECTORY ${_dvs_cli11_shim})
  file(CREATE_LINK ${DVS_CLI11_HEADER_ROOT}/CLI ${_dvs_cli11_shim}/CLI SYMBOLIC)
  target_include_directories(dvs_cli11 SYSTEM INTERFACE ${_dvs_cli11_shim})
else()
  find_package(CLI11 2 CONFIG QUIET)
  if(TARGET CLI11::CLI11)
    target_link_libraries(dvs_cli11 INTERFACE CLI11::CLI11)
  else()
    find_path(DVS_CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
    target_include_directories(dvs_cli11 SYSTEM INTERFACE ${DVS_CLI11_INCLUDE_DIR})
  endif()
endif()

# nlohmann-json (header-only): dvs_core's lens-profile reader and the JSON reports of dvs_eval and
# dvs_synth. One target for every build, the OpenCV-less cross and fuzz builds included; as with
# xsimd, a cross build takes the headers through a folder holding nothing else, not the host's
# /usr/include.
add_library(dvs_json INTERFACE)
add_library(dvs::json ALIAS dvs_json)
if(CMAKE_CROSSCOMPILING)
  find_path(DVS_JSON_HEADER_ROOT nlohmann/json.hpp PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH
            REQUIRED)
  set(_dvs_json_shim ${CMAKE_BINARY_DIR}/third_party_include_json)
  file(MAKE_DIRECTORY ${_dvs_json_shim})
  file(CREATE_LINK ${DVS_JSON_HEADER_ROOT}/nlohmann ${_dvs_json_shim}/nlohmann SYMBOLIC)
  target_include_directories(dvs_json SYSTEM INTERFACE ${_dvs_json_shim})
else()
  find_package(nlohmann_json 3.9 REQUIRED)
  target_link_libraries(dvs_json INTERFACE nlohmann_json::nlohmann_json)
endif()

if(DVS_WITH_OPENCV)
  find_package(OpenCV 4 REQUIRED COMPONENTS ${DVS_OPENCV_COMPONENTS})
  # Video decode/encode/mux (dvs_video): FFmpeg's libraries through pkg-config (Debian's
  # libavformat-dev, libavcodec-dev, libswscale-dev, libavutil-dev).
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(DVS_LIBAV REQUIRED IMPORTED_TARGET ${DVS_LIBAV_MODULES})
endif()

if(DVS_BUILD_TESTS)
  if(CMAKE_CROSSCOMPILING)
    # Debian ships GoogleTest's source; build it for the target instead of needing an arm64 package.
    set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
    set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
    add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
  else()
    find_package(GTest REQUIRED)
  endif()
  include(GoogleTest)
endif()

if(DVS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
