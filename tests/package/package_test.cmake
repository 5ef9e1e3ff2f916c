# ctest's package_install_consumer (tests/package/CMakeLists.txt), run as cmake -P:
#  1. cmake --install the build tree into a fresh temporary prefix;
#  2. configure, build and run tests/package/consumer against it through find_package(dvs);
#  3. move the whole prefix elsewhere and compile + run the same example through pkg-config;
#  4. run the moved dvs_run: it must find the moved share/dvs weights; a lone copy of dvs_run
#     must refuse, naming the places it looked in.
# Inputs (-D): BUILD_DIR SOURCE_DIR GENERATOR MAKE_PROGRAM CXX LAUNCHER WITH_VIDEO SHARED
#              INSTALLED_WEIGHTS_DIR
cmake_minimum_required(VERSION 3.25)

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "package test: ${what} failed (${rc}):\n${ARGN}\n${out}\n${err}")
  endif()
  set(run_out "${out}" PARENT_SCOPE)
  set(run_err "${err}" PARENT_SCOPE)
endfunction()

execute_process(COMMAND mktemp -d --tmpdir dvs_package_test.XXXXXX OUTPUT_VARIABLE tmp
                OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT IS_DIRECTORY "${tmp}")
  message(FATAL_ERROR "package test: mktemp -d failed")
endif()
set(prefix ${tmp}/prefix)

run("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(f lib/cmake/dvs/dvsConfig.cmake lib/cmake/dvs/dvsConfigVersion.cmake
          lib/pkgconfig/dvs.pc share/dvs/dvs_default.dvsw include/dvs/core/online/online_stabilizer.hpp)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "package test: the install has no ${f}")
  endif()
endforeach()

set(consumer_args -G ${GENERATOR} -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX}
                  -DCMAKE_PREFIX_PATH=${prefix} -DCONSUMER_WITH_VIDEO=${WITH_VIDEO})
if(MAKE_PROGRAM)
  list(APPEND consumer_args -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM})
endif()
if(LAUNCHER)
  list(APPEND consumer_args -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
run("configure the consumer" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/package/consumer
    -B ${tmp}/consumer ${consumer_args})
run("build the consumer" ${CMAKE_COMMAND} --build ${tmp}/consumer)
run("run the consumer (EIS)" ${tmp}/consumer/embed_online)
message(STATUS "consumer: ${run_out}")
run("run the consumer (learned)" ${tmp}/consumer/embed_online ${prefix}/share/dvs/dvs_default.dvsw)
message(STATUS "consumer: ${run_out}")
if(WITH_VIDEO)
  run("run the dvs::video consumer" ${tmp}/consumer/probe_video
      ${SOURCE_DIR}/tests/data/phone-sample/sample.mp4)
  message(STATUS "consumer: ${run_out}")
endif()

# A moved install: the CMake package and dvs.pc are relocatable, the tools find their weights
# relative to themselves.
set(moved ${tmp}/moved)
file(RENAME ${prefix} ${moved})
set(ENV{PKG_CONFIG_PATH} ${moved}/lib/pkgconfig)
find_program(PKG_CONFIG pkg-config REQUIRED)
run("pkg-config" ${PKG_CONFIG} --cflags --libs dvs)
separate_arguments(pc_flags UNIX_COMMAND "${run_out}")
if(NOT pc_flags MATCHES "-I${moved}/")
  message(FATAL_ERROR "package test: dvs.pc does not follow the moved prefix: ${run_out}")
endif()
run("compile with pkg-config" ${CXX} -std=c++20 -O1 ${SOURCE_DIR}/tests/package/consumer/embed_online.cpp
    -o ${tmp}/embed_online_pc ${pc_flags})
if(SHARED)
  # pkg-config gives no run path: a shared libdvs is found the way docs/embedding.md says.
  set(ENV{LD_LIBRARY_PATH} "${moved}/lib:$ENV{LD_LIBRARY_PATH}")
endif()
run("run the pkg-config build" ${tmp}/embed_online_pc)
unset(ENV{LD_LIBRARY_PATH})

if(WITH_VIDEO)
  unset(ENV{DVS_WEIGHTS})
  run("the moved dvs_run" ${moved}/bin/dvs_run ${SOURCE_DIR}/tests/data/phone-sample/sample.mp4
      -o ${tmp}/out.mp4 --max-frames 2 --quiet --sensor-only)
  if(NOT run_err MATCHES "weights [^\n]*moved/share/dvs/dvs_default.dvsw \\(beside the executable\\)")
    message(FATAL_ERROR "package test: the moved dvs_run did not use the moved weights:\n${run_err}")
  endif()
endif()
# A lone copy of a static dvs_run (a shared one would not even find its libraries) with no
# weights anywhere near it. Skipped when the configured prefix really holds installed weights.
if(WITH_VIDEO AND NOT SHARED AND NOT EXISTS ${INSTALLED_WEIGHTS_DIR}/dvs_default.dvsw)
  file(MAKE_DIRECTORY ${tmp}/lone)
  file(COPY ${moved}/bin/dvs_run DESTINATION ${tmp}/lone)
  execute_process(COMMAND ${tmp}/lone/dvs_run ${SOURCE_DIR}/tests/data/phone-sample/sample.mp4
                  -o ${tmp}/out2.mp4 RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(rc EQUAL 0 OR NOT err MATCHES "no weight file found; looked in:" OR NOT err MATCHES "${tmp}/lone")
    message(FATAL_ERROR "package test: a dvs_run without weights must refuse and list the "
                        "places it tried (exit ${rc}):\n${err}")
  endif()
  if(EXISTS ${tmp}/out2.mp4)
    message(FATAL_ERROR "package test: the refusing dvs_run wrote an output")
  endif()
endif()

file(REMOVE_RECURSE ${tmp})
message(STATUS "package test: install, find_package, pkg-config, relocated dvs_run: ok")
