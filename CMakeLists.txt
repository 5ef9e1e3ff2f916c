cmake_minimum_required(VERSION 3.25)
project(dvs VERSION 0.1.0 LANGUAGES CXX)

# DVS_WITH_OPENCV=OFF builds only dvs_engine + dvs_core, their tests and the tools that need no
# OpenCV: the configuration for bare boards and for the aarch64 cross build in CI.
option(DVS_WITH_OPENCV "Build the OpenCV video layer (dvs_video) and the video tools" ON)
option(DVS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DVS_BUILD_BENCH "Build the Google Benchmark microbenchmarks" ON)
option(DVS_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(DVS_NATIVE "Compile everything with -march=native (binaries then only run on this CPU)" OFF)
option(DVS_FUZZ "Build libFuzzer targets (needs clang)" OFF)
set(DVS_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(DvsFlags)
include(DvsDependencies)
include(DvsSimd)
include(DvsVersion)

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
