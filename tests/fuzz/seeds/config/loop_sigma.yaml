%YAML:1.0
---
map:
  metric_loop_sigma_m: 0.1
  metric_loop_sigma_m_per_m: 2.0
  metric_loop_sigma_rad: 0.03
