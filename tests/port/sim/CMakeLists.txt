# Tests of lcv::port_sim: the software-in-the-loop campus camera (determinism, packing, stereo
# geometry, look-alike facades, ORB features, allocation-free acquire/release, end of route) and
# the world built along a route (build_along, a KITTI pose file).
lcv_add_test(lcv_test_port_sim
  SOURCES test_sim_camera.cpp test_route_world.cpp
  LIBRARIES lcv::port_sim lcv::capture lcv::features)

if(LCV_BUILD_BENCHMARKS)
  # lcv_bench_sim: world build and ms per 640x480 stereo frame (grey and Bayer), checksum of the
  # first frames. Last line: one JSON object.
  add_executable(lcv_bench_sim bench_sim.cpp)
  target_link_libraries(lcv_bench_sim PRIVATE lcv::port_sim lcv_compile_options)
endif()
