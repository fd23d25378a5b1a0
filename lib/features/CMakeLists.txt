# lcv::features — ORB features (own allocation-free extractor; OpenCV's as the reference) spread over the image by grid bucketing, the per-frame feature record
# (keypoints + 256-bit descriptors), the fixed-capacity frame store, and the Hamming matcher that the
# pair verifier and the visual odometry share. Depends on lcv::core and OpenCV features2d.
lcv_add_module(features
  SOURCES
    src/fast_orb.cpp
    src/feature_set.cpp
    src/frame_store.cpp
    src/hamming_matcher.cpp
    src/orb_extractor.cpp
    src/orb_pattern_table.cpp
  PUBLIC_DEPENDS
    lcv::core
    lcv_deps::opencv_core
  PRIVATE_DEPENDS
    lcv_deps::opencv_features2d)
# Same floating-point results on x86-64 and aarch64: no fused multiply-add contraction.
target_compile_options(lcv_features PRIVATE -ffp-contract=off)
