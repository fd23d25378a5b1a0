%YAML:1.0
# The soak drive (tests/firmware_demo/check_soak.sh; ctest label `soak`): the campus demo's route
# grid (4 x 3 blocks of 60 m, 0.4 m per frame) and its capacities (frame store 4000, the
# sampler's 60 000-frame ring, the database, the map) at 320x240, so that 100 000 frames (40 km,
# every ring and store wrapping) take about half an hour on one x86 core rather than 75 minutes.
# check_soak.sh replaces the frame count below with its FRAMES argument.
demo:
  frame_rate_hz: 10.0
sim:
  seed: 1
  route_seed: 1
  frames: 100000
  metres_per_frame: 0.4
camera:
  width: 320
  height: 240
  focal: 250.0
  baseline: 0.12
features:
  max_features: 300
  candidate_features: 900
frame_store:
  capacity: 4000
guided_sampling:
  setting: "7"
  minimum_travel_m: 100.0
checkpoint:
  period_s: 30.0
