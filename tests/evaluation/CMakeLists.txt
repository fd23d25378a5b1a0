lcv_add_test(lcv_test_evaluation
  SOURCES
    test_metrics.cpp
    test_route_and_simulator.cpp
  LIBRARIES lcv::evaluation)
