# libdvs_core: sensors, rotation pipeline (float and fixed point), warp mesh, features, the
# network, losses, the online stabilizer. Depends on dvs_engine and Eigen; never on OpenCV.
add_library(dvs_core ${DVS_LIBRARY_TYPE}
  src/quaternion.cpp
)
dvs_library(dvs_core core)
target_include_directories(dvs_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# nlohmann-json (the lens-profile reader) is header-only and used inside dvs_core's sources only.
target_link_libraries(dvs_core PUBLIC dvs_engine Eigen3::Eigen
                               PRIVATE $<BUILD_INTERFACE:dvs_warnings> $<BUILD_INTERFACE:dvs::json>)

# Each area adds its sources with target_sources(dvs_core ...) from src/<area>/CMakeLists.txt.
# The list is the layer order, bottom first: an area includes only the ones before it
# (docs/architecture.md §2; tools/layer_arrows.py lists the arrows that run back up).
foreach(area io sensors geometry lens motion mesh fixed recording sync smoothing model losses training horizon online)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${area}/CMakeLists.txt)
    add_subdirectory(src/${area})
  endif()
endforeach()
