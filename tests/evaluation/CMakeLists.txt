lcv_add_test(lcv_test_evaluation
  SOURCES
    test_evaluation_run.cpp
    test_metrics.cpp
    test_paper_figures.cpp
    test_route_and_simulator.cpp
  LIBRARIES lcv::evaluation)

# Cross-target determinism (docs/determinism.md): lcv_eval on the first 1600 frames of KITTI 00
# (constraint level, setting 7, seed 1) must reproduce the digest of every verification decision
# and of the report's non-timing fields in tests/golden/ -- one file for host, asan and aarch64.
# About 1.5 s on the host, 1 min under qemu. Regenerate: toolchains/regenerate_golden.sh.
set(lcv_kitti00 ${LCV_DATA_DIR}/trajectories/KITTI_00_gt.txt)
if(EXISTS ${lcv_kitti00})
  add_test(NAME lcv_eval_golden_kitti00
           COMMAND lcv_eval --trajectory ${lcv_kitti00} --frames 1600 --setting 7 --seed 1
                   --map-solves 2 --quiet
                   --digest ${CMAKE_CURRENT_BINARY_DIR}/lcv_eval_kitti00_s7.digest
                   --golden ${PROJECT_SOURCE_DIR}/tests/golden/lcv_eval_kitti00_s7.txt
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(lcv_eval_golden_kitti00 PROPERTIES LABELS "golden" TIMEOUT 900)
  # The realism switches off (tests/evaluation/former_simulator.yaml) give back the simulator as
  # it was, draw for draw: the golden file recorded before they existed (never regenerated).
  add_test(NAME lcv_eval_golden_kitti00_former
           COMMAND lcv_eval --trajectory ${lcv_kitti00} --frames 1600 --setting 7 --seed 1
                   --map-solves 2 --quiet
                   --config ${CMAKE_CURRENT_SOURCE_DIR}/former_simulator.yaml
                   --digest ${CMAKE_CURRENT_BINARY_DIR}/lcv_eval_kitti00_s7_former.digest
                   --golden ${PROJECT_SOURCE_DIR}/tests/golden/lcv_eval_kitti00_s7_former.txt
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(lcv_eval_golden_kitti00_former PROPERTIES LABELS "golden" TIMEOUT 900)
else()
  message(STATUS "lcv_eval_golden_kitti00: ${lcv_kitti00} not found, golden test not registered")
endif()
