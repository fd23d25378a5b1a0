lcv_add_test(lcv_test_map
  SOURCES
    test_loop_budget.cpp
    test_main_map.cpp
    test_online_map.cpp
  LIBRARIES lcv::map lcv::guided_sampling)
target_include_directories(lcv_test_map PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../guided_sampling)

if(LCV_BUILD_BENCHMARKS)
  # lcv_bench_map_slices: online-map slice solves with and without the analysis headroom
  # (docs/pose_graph.md "Headroom"). Last line: one JSON object.
  add_executable(lcv_bench_map_slices bench_map_slices.cpp)
  target_link_libraries(lcv_bench_map_slices PRIVATE lcv::map lcv::guided_sampling lcv::port lcv_test_support
                                                     lcv_compile_options)
  target_include_directories(lcv_bench_map_slices PRIVATE
                             ${CMAKE_CURRENT_SOURCE_DIR}/../guided_sampling)
endif()
