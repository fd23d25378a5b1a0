# Tests of lcv::pipeline: the stage timing table, the configuration, and the whole per-frame loop
# on the real EuRoC excerpt (../shared/data/images/euroc_micro) and on the simulated campus
# (port/sim: an integration test of the camera port and the pipeline).
lcv_add_test(lcv_test_pipeline
  SOURCES test_stage_timing.cpp test_pipeline_config.cpp test_pipeline_bad_inputs.cpp
          test_pipeline_euroc.cpp
          test_pipeline_sim.cpp test_pipeline_online_map.cpp test_degrade_ladder.cpp
          test_pipeline_wcet.cpp wcet_inputs.cpp
  LIBRARIES lcv::pipeline lcv::port_sim lcv::evaluation)
target_compile_definitions(lcv_test_pipeline PRIVATE
                           LCV_DEFAULT_VOCABULARY="${LCV_DEFAULT_VOCABULARY}")
# Under the sanitizers (Debug, ~25x slower) and under qemu-aarch64 (~50x slower) the simulated
# drive is cut to its first 30 frames: the same code paths (memory errors, the ARM build's
# arithmetic); the loop and ATE assertions need the whole 700-frame drive and run in the host
# Release build (the aarch64 demo still runs the simulated campus end to end under qemu:
# FirmwareDemo.SimulatedCampus).
if(LCV_SANITIZE OR CMAKE_CROSSCOMPILING)
  target_compile_definitions(lcv_test_pipeline PRIVATE LCV_SHORT_SIMULATION=1)
endif()
# The longest tests start first (seconds under qemu-aarch64, one core; tests/CMakeLists.txt).
lcv_test_costs(170 PipelineEuroc.SameFramesSameDecisions)
lcv_test_costs(170 PipelineEuroc.RunsEndToEndWithKVerificationsAndNoAllocationsOutsideOrb)
lcv_test_costs(100 PipelineSim.LoopsAreFoundVerifiedAndCorrectTheTrajectory)

# lcv_bench_wcet: the worst-case timing benchmark (bench_wcet.cpp; adversarial inputs of
# wcet_inputs.hpp). Built in every preset, the cross build included, so that the board runs the
# same benchmark: it needs neither Ceres nor Google Benchmark. Its long run is the ctest label
# `wcet`, left out of the default test presets (CMakePresets.json); run it pinned by hand:
# `taskset -c 1 build/host/bin/lcv_bench_wcet` (docs/timing_budget.md).
add_executable(lcv_bench_wcet bench_wcet.cpp wcet_inputs.cpp)
target_link_libraries(lcv_bench_wcet PRIVATE lcv_test_support lcv::pipeline lcv::port
                                             lcv_compile_options)
target_compile_definitions(lcv_bench_wcet PRIVATE
  LCV_DEFAULT_VOCABULARY="${LCV_DEFAULT_VOCABULARY}"
  LCV_WCET_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/wcet_campus.yaml")
add_test(NAME lcv_bench_wcet_long COMMAND lcv_bench_wcet --frames 20000
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(lcv_bench_wcet_long PROPERTIES LABELS "wcet" TIMEOUT 7200)

# The whole-pipeline golden digest (test_golden_pipeline.cpp, docs/determinism.md): 300 campus
# frames, every decision against tests/golden/pipeline_campus300.txt, with the own ORB (integer,
# the same on every target; OpenCV's ORB is not: docs/determinism.md). Its own executable; label
# `golden`, as lcv_eval's golden test, in the default test command of every preset.
add_executable(lcv_test_golden_pipeline test_golden_pipeline.cpp)
target_link_libraries(lcv_test_golden_pipeline PRIVATE lcv_test_support lcv::pipeline
                      lcv::port_sim GTest::gtest GTest::gtest_main lcv_compile_options)
target_compile_definitions(lcv_test_golden_pipeline PRIVATE
                           LCV_DEFAULT_VOCABULARY="${LCV_DEFAULT_VOCABULARY}"
                           LCV_GOLDEN_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_test(NAME lcv_golden_pipeline_campus300 COMMAND lcv_test_golden_pipeline
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# COST: 50 s under qemu, started early (tests/CMakeLists.txt, lcv_test_costs).
set_tests_properties(lcv_golden_pipeline_campus300 PROPERTIES LABELS "golden" TIMEOUT 1800 COST 60)
