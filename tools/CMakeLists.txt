# Thin command-line fronts over the libraries, one folder each. Every executable lands in
# <build>/tools/ whichever folder defines it. Tools that need OpenCV are skipped without it.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set(DVS_TOOLS_WITHOUT_OPENCV dvs_sysinfo dvs_capture_example)
file(GLOB tool_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT tool_dirs)
foreach(tool IN LISTS tool_dirs)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    continue()
  endif()
  if(NOT DVS_WITH_OPENCV AND NOT tool IN_LIST DVS_TOOLS_WITHOUT_OPENCV)
    continue()
  endif()
  add_subdirectory(${tool} ${CMAKE_CURRENT_BINARY_DIR}/build_${tool})
endforeach()

# Installed into <prefix>/bin; with shared libraries they find them in <prefix>/lib by a
# relative run path, so an installed tree can be moved as a whole.
if(DVS_INSTALL)
  foreach(tool IN LISTS tool_dirs)
    if(TARGET ${tool})
      set_target_properties(${tool} PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
      install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    endif()
  endforeach()
endif()
