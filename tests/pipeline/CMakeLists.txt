# Tests of lcv::pipeline: the stage timing table, the configuration, and the whole per-frame loop
# on the real EuRoC excerpt (../shared/data/images/euroc_micro).
lcv_add_test(lcv_test_pipeline
  SOURCES test_stage_timing.cpp test_pipeline_config.cpp test_pipeline_euroc.cpp
  LIBRARIES lcv::pipeline)
target_compile_definitions(lcv_test_pipeline PRIVATE
                           LCV_DEFAULT_VOCABULARY="${LCV_DEFAULT_VOCABULARY}")
