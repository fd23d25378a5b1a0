%YAML:1.0
---
features:
  angle_bins: 360
