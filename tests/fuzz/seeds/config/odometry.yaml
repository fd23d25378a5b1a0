%YAML:1.0
---
odometry:
  subpixel_radius: 8
  subpixel_search: 4
  min_disparity_px: 0.05
  max_translation_m: 2.0
  subpixel_fit: equiangular
