// The pipeline configuration the simulated-camera tests start from: every key at its default,
// the SimCamera's stereo model, grey images. Each test then sets the capacities it needs.
#pragma once

#include <cstdint>

#include "lcv/core/config.hpp"
#include "lcv/pipeline/pipeline_config.hpp"
#include "lcv/port/sim_camera.hpp"

namespace lcv::test {

/// One 30 m block driven at 0.5 m a frame (a 120 m lap: revisits after 100 m of travel), grey.
inline port::SimOptions small_block_drive(std::uint32_t frames) {
  port::SimOptions sim;
  sim.route.blocks_x = 1;
  sim.route.blocks_y = 1;
  sim.route.block_metres = 30.0;
  sim.route.corner_radius_m = 6.0;
  sim.route.metres_per_frame = 0.5;
  sim.route.frames = frames;
  sim.bayer = BayerPattern::kNone;
  return sim;
}

inline void sim_camera_config(const port::SimCamera& camera, PipelineConfig* config) {
  ConfigSchema schema;
  declare_pipeline_config(&schema, config);
  apply_config_defaults(schema);
  const port::SimCameraModel model = camera.camera_model();
  config->camera = StereoCameraModel{model.width,    model.height,   model.focal,
                                     model.center_x, model.center_y, model.baseline};
  config->decoder_bayer = "none";
}

}  // namespace lcv::test
