# Tests of lcv::features: the Hamming matcher against a naive reference, the frame store's
# overwrite rule, and ORB extraction with grid bucketing on a real EuRoC image.
lcv_add_test(lcv_test_features
  SOURCES test_hamming_matcher.cpp test_frame_store.cpp test_orb_extractor.cpp
  LIBRARIES lcv::features lcv::capture)
