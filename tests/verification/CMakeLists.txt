# Tests of lcv::verification (the pair verifier) on synthetic correspondences and on the real images
# of ../shared/data/images (euroc_loop_pairs, rtabmap_samples). OpenCV's calib3d/features2d serve as
# the reference only.
lcv_add_test(lcv_test_verification
  SOURCES
    test_fundamental_ransac.cpp
    test_loop_pose.cpp
    test_pair_verifier.cpp
    test_euroc_loop_pairs.cpp
    test_rtabmap_samples.cpp
  LIBRARIES lcv::verification lcv::capture lcv_deps::opencv_calib3d lcv_deps::opencv_features2d)

if(LCV_BUILD_BENCHMARKS)
  # lcv_bench_verify: our verifier against OpenCV's BFMatcher + findFundamentalMat on the real pairs,
  # plus feature extraction and stereo VO time per frame. Last line: one JSON object.
  add_executable(lcv_bench_verify bench_verify.cpp)
  target_link_libraries(lcv_bench_verify PRIVATE lcv_test_support lcv::verification lcv::capture
                        lcv_deps::opencv_calib3d lcv_deps::opencv_features2d lcv_compile_options)
  if(TARGET lcv::odometry)
    target_link_libraries(lcv_bench_verify PRIVATE lcv::odometry)
    target_compile_definitions(lcv_bench_verify PRIVATE LCV_BENCH_HAS_ODOMETRY)
  endif()
endif()
