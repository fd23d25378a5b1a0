# Tests of lcv::place_recognition: vocabulary training, the file format (round trip, truncation,
# corruption), the database's add/query/eviction invariants and allocation-freedom on synthetic
# descriptors, and recall@N on the real rtabmap_samples images with cv::ORB's features and the
# shipped vocabulary of cv::ORB's descriptors (trained on EuRoC, never on those images).
lcv_add_test(lcv_test_place_recognition
  SOURCES test_vocabulary.cpp test_database.cpp test_rtabmap_recall.cpp
  LIBRARIES lcv::place_recognition lcv::capture)
target_compile_definitions(lcv_test_place_recognition PRIVATE
                           LCV_OPENCV_VOCABULARY="${LCV_OPENCV_VOCABULARY}")

if(LCV_BUILD_BENCHMARKS)
  # lcv_bench_retrieval: query time against database size (synthetic), bytes per frame, and the
  # real-image recall. Last line: one JSON object.
  add_executable(lcv_bench_retrieval bench_retrieval.cpp)
  target_link_libraries(lcv_bench_retrieval PRIVATE lcv_test_support lcv::place_recognition
                        lcv::capture lcv_compile_options)
  target_compile_definitions(lcv_bench_retrieval PRIVATE
                             LCV_OPENCV_VOCABULARY="${LCV_OPENCV_VOCABULARY}")
endif()
