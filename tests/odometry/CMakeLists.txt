# Tests of lcv::odometry: stereo VO on a synthetic textured scene rendered from known poses, and on
# the 95 real EuRoC frames of euroc_micro (rectified by lcv::capture).
lcv_add_test(lcv_test_odometry
  SOURCES test_synthetic_odometry.cpp test_euroc_odometry.cpp
  LIBRARIES lcv::odometry lcv::capture)
# Under the sanitizers and qemu-aarch64 the EuRoC VO test runs the first 24 of the 95 frames (the
# same code on the ARM build's arithmetic; all 95 took 150 s under qemu, 48 took 118 s); it starts first.
if(LCV_SANITIZE OR CMAKE_CROSSCOMPILING)
  target_compile_definitions(lcv_test_odometry PRIVATE LCV_SHORT_SIMULATION=1)
endif()
lcv_test_costs(150 StereoOdometryEuroc.RectifiedMatchesAreRowAlignedAndMotionIsSmooth)
