# Tests of lcv::features: the Hamming matcher against a naive reference, the frame store's
# overwrite rule, ORB extraction with grid bucketing on a real EuRoC image (OpenCV), and the own
# ORB (FastOrbExtractor): determinism, budget, allocations, work bound, rotation, quality.
# The own ORB's pattern learner (orb_pattern_learner.hpp): a development tool and test helper,
# never linked into the library or the firmware. lcv_learn_orb_pattern writes its result, the
# committed table lib/features/src/orb_pattern_table.cpp (docs/vision.md says how).
add_library(lcv_orb_pattern_learner STATIC orb_pattern_learner.cpp)
target_include_directories(lcv_orb_pattern_learner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lcv_orb_pattern_learner PUBLIC lcv::features PRIVATE lcv_compile_options)
if(TARGET lcv::port_sim)
  add_executable(lcv_learn_orb_pattern learn_orb_pattern.cpp)
  target_link_libraries(lcv_learn_orb_pattern PRIVATE lcv_orb_pattern_learner lcv::capture
                        lcv::port_sim lcv_compile_options)
  target_compile_definitions(lcv_learn_orb_pattern PRIVATE LCV_DATA_DIR="${LCV_DATA_DIR}")
endif()

lcv_add_test(lcv_test_features
  SOURCES test_hamming_matcher.cpp test_frame_store.cpp test_orb_extractor.cpp test_fast_orb.cpp
          test_orb_pattern_learner.cpp
  LIBRARIES lcv::features lcv::capture lcv_deps::opencv_calib3d lcv_orb_pattern_learner)

if(LCV_BUILD_BENCHMARKS)
  # lcv_bench_features: the own ORB against cv::ORB (same counts and pyramid) on euroc_micro and
  # on rendered campus frames: ms per image, allocations per call, repeatability, and the
  # downstream effect (VO drift, verification, retrieval) with each. Last line: JSON.
  add_executable(lcv_bench_features bench_features.cpp)
  target_link_libraries(lcv_bench_features PRIVATE lcv_test_support lcv::features lcv::capture
                        lcv::odometry lcv::verification lcv::place_recognition lcv::evaluation
                        lcv::pipeline lcv_deps::opencv_calib3d lcv_compile_options)
  # real_images.hpp (lcv_bench_verify's pairs) and rtabmap_recall.hpp (the retrieval protocol).
  target_include_directories(lcv_bench_features PRIVATE ${PROJECT_SOURCE_DIR}/tests/verification
                             ${PROJECT_SOURCE_DIR}/tests/place_recognition)
  if(TARGET lcv::port_sim)
    target_link_libraries(lcv_bench_features PRIVATE lcv::port_sim)
    target_compile_definitions(lcv_bench_features PRIVATE LCV_BENCH_HAS_SIM)
  endif()
endif()
