cmake_minimum_required(VERSION 3.25)
project(dvs VERSION 0.1.0 LANGUAGES CXX)

# DVS_WITH_OPENCV=OFF builds only dvs_engine + dvs_core, their tests and the tools that need no
# OpenCV: the configuration for bare boards and for the aarch64 cross build in CI.
option(DVS_WITH_OPENCV "Build the OpenCV video layer (dvs_video) and the video tools" ON)
# Embedded with add_subdirectory, dvs builds its libraries and tools only: the suite, the
# benchmarks and the install rules are the top-level project's business unless asked for.
option(DVS_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(DVS_BUILD_BENCH "Build the Google Benchmark microbenchmarks" ${PROJECT_IS_TOP_LEVEL})
option(DVS_INSTALL "Generate the install rules and the CMake / pkg-config package"
       ${PROJECT_IS_TOP_LEVEL})
# Like BUILD_SHARED_LIBS, for dvs's own three libraries only. They are position-independent
# either way, so the static ones can go into someone else's shared library.
if(BUILD_SHARED_LIBS)
  set(_dvs_shared_default ON)
else()
  set(_dvs_shared_default OFF)
endif()
option(DVS_BUILD_SHARED "Build dvs_engine, dvs_core and dvs_video as shared libraries"
       ${_dvs_shared_default})
option(DVS_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(DVS_NATIVE "Compile everything with -march=native (binaries then only run on this CPU)" OFF)
option(DVS_FUZZ "Build libFuzzer targets (needs clang)" OFF)
set(DVS_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")

# Release by default, but only for our own build: a parent project's build type is its own.
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(DvsFlags)
include(DvsDependencies)
include(DvsSimd)
include(DvsVersion)
include(DvsLibrary)

if(DVS_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(engine)
add_subdirectory(stabilizer)
add_subdirectory(tools)
if(DVS_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(DVS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DVS_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(DVS_INSTALL)
  include(DvsInstall)
endif()
