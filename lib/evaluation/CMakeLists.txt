# lcv::evaluation — offline evaluation of the guided sampler: ground-truth routes (KITTI pose files,
# the built-in campus route), the constraint-level simulator with its verification oracle, the
# paper's precision-recall metrics, SVG plots, and lcv_eval's run with its report writers
# (evaluation_run.hpp). Allocates freely: it is not on the per-frame path of the robot.
lcv_add_module(evaluation
  SOURCES
    src/constraint_simulator.cpp
    src/evaluation_run.cpp
    src/metrics.cpp
    src/paper_figures.cpp
    src/route.cpp
    src/svg_plot.cpp
  PUBLIC_DEPENDS
    lcv::guided_sampling
    lcv::map
    lcv::geometry
    lcv::core)
target_compile_options(lcv_evaluation PRIVATE -ffp-contract=off)
