#include "lcv/guided_sampling/sampler_config.hpp"

#include <string>

namespace lcv {

Result<GuidedSamplerOptions> GuidedSamplerConfig::options() const {
  Result<SamplingSetting> parsed = parse_setting(setting.c_str());
  if (!parsed.ok()) {
    return parsed.status().with_prefix("key 'guided_sampling.setting'");
  }
  GuidedSamplerOptions result = values;
  result.setting = *parsed;
  return result;
}

void declare_guided_sampler_config(ConfigSchema* schema, GuidedSamplerConfig* config) {
  GuidedSamplerOptions& o = config->values;
  const GuidedSamplerOptions d;
  // The accepted names come from the strategy table (strategy.hpp).
  schema->add_string("guided_sampling.setting", &config->setting, kDefaultSettingName,
                     std::string("the sampling strategy: ") + strategy_names_text() +
                         " (the shipped default, setting " + kDefaultSettingName + ")",
                     strategy_names());
  schema->add_integer<std::size_t>("guided_sampling.pairs_per_frame", &o.pairs_per_frame,
                                   d.pairs_per_frame, 1, 1000, "K: verifications per frame");
  schema->add_integer<std::size_t>("guided_sampling.candidates_per_frame", &o.candidates_per_frame,
                                   d.candidates_per_frame, 1, 1000,
                                   "N_t: retrieval candidates per frame");
  schema->add_integer<std::size_t>("guided_sampling.window", &o.window, d.window, 1, 100000,
                                   "W: frames per hypothesis window");
  schema->add_integer<std::uint32_t>("guided_sampling.inlier_threshold", &o.inlier_threshold,
                                     d.inlier_threshold, 1, 100000,
                                     "TH: matched iff RANSAC inliers >= TH (paper: 8)");
  schema->add_real("guided_sampling.consistency_threshold_m", &o.consistency_threshold_m,
                   d.consistency_threshold_m, 0.0, 1e6, "T_p: consistency distance (m)");
  schema->add_real("guided_sampling.minimum_travel_m", &o.minimum_travel_m, d.minimum_travel_m, 0.0,
                   1e7, "pairs with less travel between them are trivial (m)");
  schema->add_integer<std::size_t>("guided_sampling.constraint_capacity", &o.constraint_capacity,
                                   d.constraint_capacity, 1, 4000000000ULL,
                                   "constraints held (ring; the oldest is overwritten)");
  schema->add_integer<std::size_t>("guided_sampling.verified_history", &o.verified_history,
                                   d.verified_history, 1, 4000000000ULL,
                                   "verified pairs remembered so none is verified twice");
  schema->add_integer<std::size_t>("guided_sampling.frame_capacity", &o.frame_capacity,
                                   d.frame_capacity, 2, 4000000000ULL, "odometry frames held");
  schema->add_integer<std::size_t>("guided_sampling.hypotheses", &o.hypotheses.capacity,
                                   d.hypotheses.capacity, 1, 1000000, "M: hypotheses held");
  schema->add_integer<std::size_t>("guided_sampling.cycle_nodes", &o.hypotheses.cycle_nodes,
                                   d.hypotheses.cycle_nodes, 2, 100000,
                                   "nodes of a hypothesis cycle pose graph");
  schema->add_real("guided_sampling.translation_sigma_per_metre",
                   &o.hypotheses.translation_sigma_per_metre,
                   d.hypotheses.translation_sigma_per_metre, 1e-6, 10.0,
                   "odometry edge translation sigma per metre travelled");
  schema->add_real("guided_sampling.rotation_sigma_per_metre",
                   &o.hypotheses.rotation_sigma_per_metre, d.hypotheses.rotation_sigma_per_metre,
                   1e-7, 10.0, "odometry edge rotation sigma (rad) per metre travelled");
  schema->add_real("guided_sampling.loop_sigma_m", &o.hypotheses.loop_sigma,
                   d.hypotheses.loop_sigma, 1e-3, 1e4,
                   "sigma of a hypothesis' position-only loop edge (m)");
  schema->add_integer<std::size_t>("guided_sampling.probe_limit", &o.probe_limit, d.probe_limit, 1,
                                   100000,
                                   "TS/NS rejection-sampling probe blocks: 2 K this per frame");
  schema->add_integer<std::size_t>(
      "guided_sampling.draw_probe_limit", &o.draw_probe_limit, d.draw_probe_limit, 0, 10000000,
      "most probe blocks one TS/NS draw may use of its frame's (0: all it has left)");
  schema->add_integer<std::size_t>("guided_sampling.weight_checks_per_frame",
                                   &o.weight_checks_per_frame, d.weight_checks_per_frame, 0,
                                   100000000, "importance-weight consistency checks per frame");
  schema->add_integer<std::size_t>(
      "guided_sampling.weight_checks_per_block", &o.weight_checks_per_block,
      d.weight_checks_per_block, 0, 100000,
      "weight checks a frame gives up per block its TS / NS draws probed");
  schema->add_integer<std::size_t>("guided_sampling.weight_checks_minimum",
                                   &o.weight_checks_minimum, d.weight_checks_minimum, 0, 100000000,
                                   "weight checks every frame spends at least");
  schema->add_integer<std::size_t>("guided_sampling.matched_log_capacity", &o.matched_log_capacity,
                                   d.matched_log_capacity, 1, 100000000,
                                   "matched constraints the importance weights count");
  schema->add_integer<std::size_t>(
      "guided_sampling.horizon_retirements_per_frame", &o.horizon_retirements_per_frame,
      d.horizon_retirements_per_frame, 1, 100000000,
      "chain steps per frame retiring constraints whose frame left the frame store");
  schema->add_integer<std::uint64_t>("guided_sampling.seed", &o.seed, d.seed, 0,
                                     std::uint64_t{1} << 53U, "seed of the sampler's generator");
}

}  // namespace lcv
