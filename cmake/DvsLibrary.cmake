# dvs_library(<target> <export-name>): what every one of dvs's own libraries shares.
# - static or shared by DVS_BUILD_SHARED (the caller passes ${DVS_LIBRARY_TYPE} to add_library);
# - position-independent code always, so a static dvs can be linked into a shared library;
# - the name dvs::<export-name>, the same from add_subdirectory as from find_package(dvs);
# - C++20 as a usage requirement (the headers use std::span and concepts-era library types).
if(DVS_BUILD_SHARED)
  set(DVS_LIBRARY_TYPE SHARED)
else()
  set(DVS_LIBRARY_TYPE STATIC)
endif()

function(dvs_library target export_name)
  set_target_properties(${target} PROPERTIES
    POSITION_INDEPENDENT_CODE ON
    EXPORT_NAME ${export_name}
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
    INSTALL_RPATH "$ORIGIN")
  target_compile_features(${target} PUBLIC cxx_std_20)
  add_library(dvs::${export_name} ALIAS ${target})
endfunction()
