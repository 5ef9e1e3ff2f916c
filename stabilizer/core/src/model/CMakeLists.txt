target_sources(dvs_core PRIVATE
  input_window.cpp
  rotation_flow.cpp
  stab_model.cpp
  weights_search.cpp
)
# Where find_default_weights looks besides the executable's own folders (weights_search.hpp):
# the configured install prefix's share/dvs, and the source weights/ for build-tree programs.
set_source_files_properties(weights_search.cpp DIRECTORY ${PROJECT_SOURCE_DIR}/stabilizer/core
  PROPERTIES COMPILE_DEFINITIONS
  "DVS_INSTALLED_WEIGHTS_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/dvs\";DVS_BUILD_TREE_DIR=\"${PROJECT_BINARY_DIR}\";DVS_SOURCE_WEIGHTS_DIR=\"${PROJECT_SOURCE_DIR}/weights\"")
