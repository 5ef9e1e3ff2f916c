# A parent project that embeds dvs with add_subdirectory (tests/package/subproject_test.cmake).
# Configured with its own CMAKE_CXX_FLAGS_RELEASE and no build type, it checks that dvs leaves
# both alone, turns its tests and benchmarks off, and offers the same dvs:: targets as the
# installed package.
cmake_minimum_required(VERSION 3.25)
project(dvs_parent LANGUAGES CXX)

set(parent_release_flags "${CMAKE_CXX_FLAGS_RELEASE}")
set(parent_build_type "${CMAKE_BUILD_TYPE}")
add_subdirectory(${DVS_SOURCE_DIR} dvs)

foreach(var DVS_BUILD_TESTS DVS_BUILD_BENCH DVS_INSTALL)
  if(${var})
    message(FATAL_ERROR "embedded dvs: ${var} is ON; it must default to OFF below a parent")
  endif()
endforeach()
get_property(cached_release_flags CACHE CMAKE_CXX_FLAGS_RELEASE PROPERTY VALUE)
if(NOT cached_release_flags STREQUAL parent_release_flags)
  message(FATAL_ERROR "embedded dvs changed the parent's CMAKE_CXX_FLAGS_RELEASE: "
                      "'${parent_release_flags}' -> '${cached_release_flags}'")
endif()
get_property(cached_build_type CACHE CMAKE_BUILD_TYPE PROPERTY VALUE)
if(NOT "${cached_build_type}" STREQUAL "${parent_build_type}")
  message(FATAL_ERROR "embedded dvs changed the parent's CMAKE_BUILD_TYPE: "
                      "'${parent_build_type}' -> '${cached_build_type}'")
endif()
set(wanted dvs::engine dvs::core)
if(DVS_WITH_OPENCV)
  list(APPEND wanted dvs::video)
endif()
foreach(t IN LISTS wanted)
  if(NOT TARGET ${t})
    message(FATAL_ERROR "embedded dvs: no target ${t}")
  endif()
endforeach()
if(TARGET dvs_core_tests OR TARGET core_model_tests)
  message(FATAL_ERROR "embedded dvs: test targets were created")
endif()

# The parent's own program, linked like any user would (configured, not built, by the test).
add_executable(parent_app ${DVS_SOURCE_DIR}/tests/package/consumer/embed_online.cpp)
target_link_libraries(parent_app PRIVATE dvs::core)
