# Warning, optimisation and sanitizer flags shared by every target of the project.
add_library(dvs_warnings INTERFACE)
target_compile_options(dvs_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(DVS_WERROR)
  target_compile_options(dvs_warnings INTERFACE -Werror)
endif()

if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # Release is -O3 -DNDEBUG with GCC already; state it so a cache from elsewhere cannot weaken it.
  set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG" CACHE STRING "" FORCE)
endif()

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
