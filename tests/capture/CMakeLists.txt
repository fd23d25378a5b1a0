# Tests of lcv::capture: PGM I/O, calibration loading (lcv's layout, EuRoC sensor.yaml), and the
# fixed-point rectification remap.
lcv_add_test(lcv_test_capture
  SOURCES test_pgm.cpp test_calibration.cpp test_rectification.cpp
  LIBRARIES lcv::capture)
