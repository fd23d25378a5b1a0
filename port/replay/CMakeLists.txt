# lcv::port_replay — dataset replay cameras (KITTI odometry, EuRoC, lcv's raw frame folders) and
# the raw frame recorder. Depends on lcv::capture (PGM reader, calibration types) and
# lcv::evaluation (KITTI pose files, for ground truth).
lcv_add_port(replay
  SOURCES
    raw_frame_writer.cpp
    replay_camera.cpp
    replay_layouts.cpp
  DEPENDS
    lcv::capture
    lcv::evaluation)
