dvs_add_test(engine_simd_tests
  SOURCES simd_level_test.cpp dot_kernel_test.cpp
  LIBS dvs_engine
  LABELS engine)

dvs_add_test(engine_kernel_tests
  SOURCES ops_kernel_test.cpp ops_gradient_test.cpp tensor_test.cpp
  LIBS dvs_engine
  LABELS engine)

dvs_add_test(engine_autodiff_tests
  SOURCES network_test.cpp tape_gradient_test.cpp weights_file_test.cpp optimizer_test.cpp
          adam_state_test.cpp
  LIBS dvs_engine
  LABELS engine)

# Its own binary: it replaces the global operator new to count allocations.
dvs_add_test(engine_allocation_tests
  SOURCES allocation_test.cpp
  LIBS dvs_engine
  LABELS engine)

# Emulated and sanitized runs are 10-30x slower: they skip the few large shapes (the small and
# odd ones, which exercise every kernel path, still run).
if(CMAKE_CROSSCOMPILING OR DVS_SANITIZE)
  set_tests_properties(engine_kernel_tests engine_autodiff_tests engine_allocation_tests
                       PROPERTIES ENVIRONMENT "DVS_ENGINE_TESTS_LIGHT=1")
endif()

# Prove that the x86 dispatch stays correct on a CPU with SSE2 only: qemu-user emulates the
# plain x86-64 CPU model (no AVX), so any AVX instruction outside the dispatched kernels traps.
find_program(DVS_QEMU_X86_64 qemu-x86_64-static)
if(DVS_QEMU_X86_64 AND NOT CMAKE_CROSSCOMPILING AND NOT DVS_SANITIZE AND NOT DVS_NATIVE
   AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  add_test(NAME engine_simd_tests_on_sse2_only_cpu
           COMMAND ${DVS_QEMU_X86_64} -cpu qemu64 $<TARGET_FILE:engine_simd_tests> --gtest_brief=1)
  set_tests_properties(engine_simd_tests_on_sse2_only_cpu PROPERTIES
                       LABELS engine ENVIRONMENT "DVS_EXPECT_BEST_SIMD=sse2")
  add_test(NAME engine_kernel_tests_on_sse2_only_cpu
           COMMAND ${DVS_QEMU_X86_64} -cpu qemu64 $<TARGET_FILE:engine_kernel_tests> --gtest_brief=1)
  set_tests_properties(engine_kernel_tests_on_sse2_only_cpu PROPERTIES
                       LABELS engine ENVIRONMENT "DVS_ENGINE_TESTS_LIGHT=1")
endif()
