# Tests mirror the modules: tests/<module>/test_*.cpp. Every test executable links the allocation
# guard of tests/support. Executables land in <build>/bin; ctest runs them (through qemu-aarch64 in
# the cross build, via CMAKE_CROSSCOMPILING_EMULATOR).
find_package(GTest REQUIRED)
include(GoogleTest)

# Real datasets live outside the repository (../shared/data); tests skip with a message when absent.
set(LCV_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of the shared datasets")

# tests/support: the allocation guard (port/'s counting allocator, whose objects every executable
# linking lcv_test_support receives) and the data folder.
add_library(lcv_test_support INTERFACE)
target_include_directories(lcv_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_sources(lcv_test_support INTERFACE $<TARGET_OBJECTS:lcv_port_allocation_counter>)
target_link_libraries(lcv_test_support INTERFACE lcv_port_allocation_counter)
target_compile_definitions(lcv_test_support INTERFACE LCV_DATA_DIR="${LCV_DATA_DIR}")

# lcv_add_test(<name> SOURCES ... LIBRARIES ...): a GoogleTest executable <build>/bin/<name>.
function(lcv_add_test name)
  cmake_parse_arguments(arg "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  target_link_libraries(${name} PRIVATE lcv_test_support ${arg_LIBRARIES} GTest::gtest
                                        GTest::gtest_main lcv_compile_options)
  # Tests run where the data folder is found relative to the source tree.
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
                       WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTIES TIMEOUT 600)
endfunction()

# lcv_test_costs(<seconds> <test> ...): ctest starts the named tests of this directory first.
# On a fresh machine (no CTestCostData.txt yet, as in CI) ctest runs tests in the order they are
# listed, and the long pipeline tests come last: under qemu one of them ran alone for minutes
# while the other core idled. A COST makes `ctest -j` start them at once. The tests are discovered
# when ctest runs (DISCOVERY_MODE PRE_TEST), so the property is set by a script that ctest
# includes after the discovery script of the same directory.
function(lcv_test_costs cost)
  set(script ${CMAKE_CURRENT_BINARY_DIR}/lcv_test_costs.cmake)
  get_property(lines DIRECTORY PROPERTY LCV_TEST_COST_LINES)
  foreach(test IN LISTS ARGN)
    # (ctest ignores a name it does not know: a test left out of this build)
    string(APPEND lines "set_tests_properties(\"${test}\" PROPERTIES COST ${cost})\n")
  endforeach()
  set_property(DIRECTORY PROPERTY LCV_TEST_COST_LINES "${lines}")
  file(WRITE ${script} "${lines}")
  get_property(included DIRECTORY PROPERTY TEST_INCLUDE_FILES)
  if(NOT script IN_LIST included)
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${script})
  endif()
endfunction()

lcv_add_test(lcv_test_support_self SOURCES support/test_allocation_guard.cpp)

lcv_add_test(lcv_test_core
  SOURCES
    core/test_arena.cpp
    core/test_bit_set.cpp
    core/test_clock.cpp
    core/test_config.cpp
    core/test_config_bad_inputs.cpp
    core/test_yaml.cpp
    core/test_crc32.cpp
    core/test_det_math.cpp
    core/test_fixed_hash_map.cpp
    core/test_json_writer.cpp
    core/test_opencv_runtime.cpp
    core/test_parse_number.cpp
    core/test_random.cpp
    core/test_record_file.cpp
    core/test_ring_buffer.cpp
    core/test_static_vector.cpp
    core/test_status.cpp
    core/test_text_format.cpp
  LIBRARIES lcv::core)

add_subdirectory(port)

# Tests (and benchmarks) of the other modules live in tests/<module>/CMakeLists.txt.
foreach(module IN LISTS LCV_MODULES)
  if(NOT module STREQUAL "core" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# The fuzz harnesses: their committed corpora replayed on every preset, and (fuzz preset) the
# fuzzers themselves.
add_subdirectory(fuzz)

# Every public header compiles on its own: one generated translation unit per header.
file(GLOB_RECURSE lcv_public_headers CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/lib/*/include/lcv/*.hpp ${PROJECT_SOURCE_DIR}/port/include/lcv/*.hpp)
set(header_check_sources "")
foreach(header IN LISTS lcv_public_headers)
  file(RELATIVE_PATH relative ${PROJECT_SOURCE_DIR} ${header})
  string(REGEX REPLACE "[/.]" "_" stem ${relative})
  set(source ${CMAKE_CURRENT_BINARY_DIR}/header_check/${stem}.cpp)
  file(CONFIGURE OUTPUT ${source} CONTENT "#include \"${header}\"\n")
  list(APPEND header_check_sources ${source})
endforeach()
add_library(lcv_header_check OBJECT ${header_check_sources})
target_link_libraries(lcv_header_check PRIVATE lcv::lcv lcv::port lcv_compile_options)
