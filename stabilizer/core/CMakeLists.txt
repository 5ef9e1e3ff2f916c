# libdvs_core: sensors, rotation pipeline (float and fixed point), warp mesh, features, the
# network, losses, the online stabilizer. Depends on dvs_engine and Eigen; never on OpenCV.
add_library(dvs_core STATIC
  src/quaternion.cpp
)
target_include_directories(dvs_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dvs_core PUBLIC dvs_engine Eigen3::Eigen PRIVATE dvs_warnings dvs::json)

# Each area adds its sources with target_sources(dvs_core ...) from src/<area>/CMakeLists.txt.
foreach(area geometry lens motion mesh sensors recording sync smoothing model losses training online horizon)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${area}/CMakeLists.txt)
    add_subdirectory(src/${area})
  endif()
endforeach()
