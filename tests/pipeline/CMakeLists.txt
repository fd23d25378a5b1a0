# Tests of lcv::pipeline: the stage timing table, the configuration, and the whole per-frame loop
# on the real EuRoC excerpt (../shared/data/images/euroc_micro) and on the simulated campus
# (port/sim: an integration test of the camera port and the pipeline).
lcv_add_test(lcv_test_pipeline
  SOURCES test_stage_timing.cpp test_pipeline_config.cpp test_pipeline_euroc.cpp
          test_pipeline_sim.cpp
  LIBRARIES lcv::pipeline lcv::port_sim lcv::evaluation)
target_compile_definitions(lcv_test_pipeline PRIVATE
                           LCV_DEFAULT_VOCABULARY="${LCV_DEFAULT_VOCABULARY}")
# Under the sanitizers (Debug, ~50x slower) the simulated drive is cut to its first 300 frames:
# the same code paths for memory errors; the loop and ATE assertions need the whole 700-frame drive
# and run in the host and aarch64 builds.
if(LCV_SANITIZE)
  target_compile_definitions(lcv_test_pipeline PRIVATE LCV_SHORT_SIMULATION=1)
endif()
