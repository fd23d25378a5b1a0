%YAML:1.0
# A short simulated drive for the runtime tests (tests/firmware_demo/check_runtime.sh): 320x240
# images on a 30 m block (a 120 m lap: revisits after 240 frames), checkpoints every 0.3 s.
demo:
  frame_rate_hz: 10.0
sim:
  frames: 420
  metres_per_frame: 0.5
  block_metres: 30.0
  blocks_x: 1
  blocks_y: 1
  corner_radius_m: 6.0
camera:
  width: 320
  height: 240
  focal: 250.0
features:
  max_features: 300
  candidate_features: 900
frame_store:
  capacity: 500
guided_sampling:
  setting: "7"
  minimum_travel_m: 60.0
map:
  # A loop budget that binds (lcv/map/loop_budget.hpp): a bucket of 10 loops, then (3000 - 10) /
  # 100 000 a frame (10 000 windows of 10 frames); the resume check holds the map's loops to that
  # over both parts of a run.
  max_windows: 10000
  max_loops: 3000
  loop_burst: 10
checkpoint:
  period_s: 0.3
