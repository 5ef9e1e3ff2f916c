# An outside project built against an installed dvs (tests/package/package_test.cmake): it knows
# dvs only through find_package(dvs) and the dvs:: targets.
cmake_minimum_required(VERSION 3.25)
project(dvs_consumer LANGUAGES CXX)

option(CONSUMER_WITH_VIDEO "Also build the dvs::video program" ON)

find_package(dvs 0.1 REQUIRED COMPONENTS engine core)

# docs/embedding.md's example: the online API of dvs::core (which brings dvs::engine).
add_executable(embed_online embed_online.cpp)
target_link_libraries(embed_online PRIVATE dvs::core)

if(CONSUMER_WITH_VIDEO)
  find_package(dvs REQUIRED COMPONENTS video)
  add_executable(probe_video probe_video.cpp)
  target_link_libraries(probe_video PRIVATE dvs::video)
endif()
