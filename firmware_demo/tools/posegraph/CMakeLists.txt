# lcv_posegraph: read a g2o file, optimise it, write the result, print the summary.
add_executable(lcv_posegraph main.cpp)
target_link_libraries(lcv_posegraph PRIVATE lcv::pose_graph lcv::port lcv_compile_options)
