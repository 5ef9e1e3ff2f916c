# Warning, optimisation and sanitizer flags shared by every target of the project. dvs_warnings
# is linked privately and only in the build tree ($<BUILD_INTERFACE:...>): it is not exported.
add_library(dvs_warnings INTERFACE)
target_compile_options(dvs_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(DVS_WERROR)
  target_compile_options(dvs_warnings INTERFACE -Werror)
endif()

if(PROJECT_IS_TOP_LEVEL AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # Release is -O3 -DNDEBUG with GCC already; state it so a cache from elsewhere cannot weaken it.
  # Only in our own build: embedded with add_subdirectory, the parent's flags are left alone.
  # A sanitizer build is for finding bugs, not speed: -O1 (the sanitizers' own advice) keeps
  # their reports exact and compiles about a third faster (CI builds the whole suite with it).
  if(DVS_SANITIZE)
    set(CMAKE_CXX_FLAGS_RELEASE "-O1 -DNDEBUG" CACHE STRING "" FORCE)
  else()
    set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG" CACHE STRING "" FORCE)
  endif()
endif()

# The options below are directory-scoped (add_compile_options in dvs's own folder), so they reach
# dvs's targets only, never a parent project's, and are not usage requirements of the package.

if(DVS_NATIVE)
  add_compile_options(-march=native)
endif()

if(DVS_SANITIZE)
  add_compile_options(-fsanitize=${DVS_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${DVS_SANITIZE})
endif()

if(DVS_FUZZ)
  # Instrument the libraries for coverage; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()
