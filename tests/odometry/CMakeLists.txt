# Tests of lcv::odometry: stereo VO on a synthetic textured scene rendered from known poses, and on
# the 95 real EuRoC frames of euroc_micro (rectified by lcv::capture).
lcv_add_test(lcv_test_odometry
  SOURCES test_synthetic_odometry.cpp test_euroc_odometry.cpp
  LIBRARIES lcv::odometry lcv::capture)
