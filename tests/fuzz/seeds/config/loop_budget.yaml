%YAML:1.0
---
map:
  max_loops: 100
  loop_burst: 60
  max_loops_per_window: 3
