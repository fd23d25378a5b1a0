lcv_add_test(lcv_test_geometry SOURCES test_lie_groups.cpp LIBRARIES lcv::geometry)
