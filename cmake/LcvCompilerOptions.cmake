# Compiler options shared by every lcv target, through the interface target lcv_compile_options.
# It is a build-only target: nothing of it is exported into the installed package.
add_library(lcv_compile_options INTERFACE)
target_compile_options(lcv_compile_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wdouble-promotion
  -Wformat=2 -Wimplicit-fallthrough)
# Every x86-64 CPU since 2008 has POPCNT; without the flag GCC calls libgcc's __popcountdi2 for
# __builtin_popcountll (measured: 7 % of lcv_eval's instructions). aarch64 inlines CNT by default.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_compile_options(lcv_compile_options INTERFACE -mpopcnt)
endif()
if(LCV_WARNINGS_AS_ERRORS)
  target_compile_options(lcv_compile_options INTERFACE -Werror)
endif()
if(LCV_SANITIZE)
  # Applied to everything built in this tree (tests and their support code included), so that
  # the sanitizer runtime sees every allocation. -O1 (assertions stay on: the preset is Debug):
  # the sanitizers' recommended level, and Eigen at -O0 made the sanitizer tests ~4x slower.
  #
  # GCC's null and alignment checks are what makes Eigen's templates slow to compile: without
  # them, measured one file at a time on this machine, tests/pose_graph/test_solver.cpp compiles
  # in 30 s instead of 70, lib/odometry/src/stereo_odometry.cpp in 29 instead of 48, and a file
  # holding only SelfAdjointEigenSolver<6x6> and <3x3> in 27 instead of 45. They stay on where
  # our own byte- and storage-level code lives (lcv::core's Arena, StaticVector, Result and the
  # record file; port/; lcv::capture's decoder): LCV_UBSAN_FULL below, used by those
  # directories. Elsewhere a null dereference is still an ASan SEGV report with its stack, a
  # misaligned Eigen object is still Eigen's own assertion (Debug), and the fuzz preset (clang)
  # keeps every check on everything it builds.
  add_compile_options(-O1 -fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-fno-sanitize=null,alignment)
    set(LCV_UBSAN_FULL -fsanitize=null,alignment)
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()
# lcv_ubsan_full(): in the calling directory, every UBSan check back on (see above).
macro(lcv_ubsan_full)
  if(LCV_UBSAN_FULL)
    add_compile_options(${LCV_UBSAN_FULL})
  endif()
endmacro()
if(LCV_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LCV_BUILD_FUZZERS needs clang (libFuzzer): use the fuzz preset")
  endif()
  # Coverage instrumentation for libFuzzer and both sanitizers in everything built; the harness
  # executables add -fsanitize=fuzzer (libFuzzer's main) at link time (tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every library target: warnings, the lcv:: alias, and an export name without the lcv_ prefix.
function(lcv_library_defaults target)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:lcv_compile_options>)
  string(REGEX REPLACE "^lcv_" "" export_name ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  add_library(lcv::${export_name} ALIAS ${target})
endfunction()
