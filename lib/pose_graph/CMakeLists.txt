# lcv::pose_graph — the Gauss-Newton pose-graph solver on CHOLMOD (graph, g2o residuals, robust
# kernels, g2o I/O, SuiteSparse allocator hooks). Depends on core and geometry, Eigen, CHOLMOD.
# BLAS and LAPACK (the ones CHOLMOD itself links) for lcv's supernodal numeric factorization.
find_library(LCV_POSE_GRAPH_BLAS_LIBRARY NAMES blas openblas REQUIRED)
find_library(LCV_POSE_GRAPH_LAPACK_LIBRARY NAMES lapack openblas REQUIRED)
lcv_add_module(pose_graph
  SOURCES
    src/g2o_io.cpp
    src/graph.cpp
    src/residual.cpp
    src/robust_kernel.cpp
    src/solver.cpp
    src/supernodal.cpp
    src/suitesparse_allocator.cpp
  PUBLIC_DEPENDS
    lcv::core
    lcv::geometry
    Eigen3::Eigen
  PRIVATE_DEPENDS
    lcv_deps::cholmod
    ${LCV_POSE_GRAPH_LAPACK_LIBRARY}
    ${LCV_POSE_GRAPH_BLAS_LIBRARY}
    ${CMAKE_DL_LIBS})
