# dvs/version.hpp in the build tree: the project version and the git revision the tree was
# configured from ("-dirty" when tracked files differ from it; "unknown" without git).
# dvs_version_header(<target>) puts it on <target>'s public include path.
set(DVS_GIT_REVISION unknown)
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short HEAD
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} RESULT_VARIABLE _dvs_git_rc
                  OUTPUT_VARIABLE _dvs_git_rev OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(_dvs_git_rc EQUAL 0 AND _dvs_git_rev)
    set(DVS_GIT_REVISION ${_dvs_git_rev})
    execute_process(COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE _dvs_git_changes
                    ERROR_QUIET)
    if(_dvs_git_changes)
      string(APPEND DVS_GIT_REVISION -dirty)
    endif()
  endif()
endif()
set(DVS_GENERATED_INCLUDE_DIR ${PROJECT_BINARY_DIR}/generated/include)
configure_file(${CMAKE_CURRENT_LIST_DIR}/version.hpp.in ${DVS_GENERATED_INCLUDE_DIR}/dvs/version.hpp
               @ONLY)

function(dvs_version_header target)
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${DVS_GENERATED_INCLUDE_DIR}>)
endfunction()
