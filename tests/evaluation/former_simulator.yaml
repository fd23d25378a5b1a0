%YAML:1.0
# The constraint simulator before its realism switches (docs/guided_sampling.md "Realism switches"):
# independent retrieval misses at p = 0.6, distance-only verification, exponential different-place
# inliers. lcv_eval_golden_kitti00_former runs with it against the golden file recorded before the
# switches existed: off, they give back the former simulator draw for draw. The sampler's probe
# budget as it was then: every TS / NS draw probes at most probe_limit (64) blocks.
guided_sampling:
  draw_probe_limit: 64
simulator:
  revisit_detection_probability: 0.6
  correlated_misses: 0
  view_direction: 0
  measured_false_inliers: 0
