# Tests of lib/pose_graph, and (host, LCV_BUILD_BENCHMARKS, Ceres found) the benchmark against Ceres.
lcv_add_test(lcv_test_pose_graph
  SOURCES
    test_datasets.cpp
    test_g2o_io.cpp
    test_pose_graph_bad_inputs.cpp
    test_residual.cpp
    test_solver.cpp
  LIBRARIES lcv::pose_graph)
lcv_test_costs(70 Datasets.Sphere2500)  # 67 s under qemu: started early (tests/CMakeLists.txt)

if(LCV_BUILD_BENCHMARKS)
  find_package(Ceres QUIET)
  if(Ceres_FOUND)
    add_executable(lcv_bench_posegraph bench_posegraph.cpp)
    target_link_libraries(lcv_bench_posegraph PRIVATE lcv::pose_graph lcv::port lcv_test_support
                                                      Ceres::ceres lcv_compile_options)
  else()
    message(STATUS "lcv: Ceres not found, lcv_bench_posegraph is not built")
  endif()
endif()
