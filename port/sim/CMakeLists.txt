# lcv::port_sim — the software-in-the-loop campus camera: procedural world (campus_world.cpp),
# column ray-casting stereo renderer (stereo_renderer.cpp) and the Camera implementation
# (sim_camera.cpp). See docs/simulator.md. lcv::capture only for its InterleaveOrder / BayerPattern
# settings, so that camera and decoder share one vocabulary.
lcv_add_port(sim
  SOURCES
    campus_world.cpp
    stereo_renderer.cpp
    sim_camera.cpp
  DEPENDS
    lcv::evaluation
    lcv::capture
    lcv::core)
# Bit-identical images across compilers and targets: no fused multiply-add contraction.
target_compile_options(lcv_port_sim PRIVATE -ffp-contract=off)
