# Tests of lcv::odometry: stereo VO on a synthetic textured scene rendered from known poses, on
# the 95 real EuRoC frames of euroc_micro (rectified by lcv::capture), and the stereo depth against
# the simulator's geometry (when the simulator is built).
set(odometry_sources test_synthetic_odometry.cpp test_euroc_odometry.cpp)
set(odometry_libraries lcv::odometry lcv::capture)
if(TARGET lcv::port_sim)
  list(APPEND odometry_sources test_sim_disparity.cpp)
  list(APPEND odometry_libraries lcv::port_sim lcv::pipeline)
endif()
lcv_add_test(lcv_test_odometry
  SOURCES ${odometry_sources}
  LIBRARIES ${odometry_libraries})
# Under the sanitizers and qemu-aarch64 the EuRoC VO test runs the first 24 of the 95 frames (the
# same code on the ARM build's arithmetic; all 95 took 150 s under qemu, 48 took 118 s); it starts
# first. The simulator depth test runs 8 frames instead of 30 there.
if(LCV_SANITIZE OR CMAKE_CROSSCOMPILING)
  target_compile_definitions(lcv_test_odometry PRIVATE LCV_SHORT_SIMULATION=1)
endif()
lcv_test_costs(150 StereoOdometryEuroc.RectifiedMatchesAreRowAlignedAndMotionIsSmooth)
