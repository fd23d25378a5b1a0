lcv_add_test(lcv_test_port_replay SOURCES test_replay_camera.cpp LIBRARIES lcv::port_replay)
