%YAML:1.0
# lcv_firmware_demo on the simulated campus (the README's first command). Every key of the
# pipeline can be set here; unknown keys are errors. `lcv_firmware_demo --help` lists the flags,
# docs/deployment.md the keys that matter on a robot. Values below are the defaults unless noted.

demo:
  frame_rate_hz: 10.0          # camera rate; the per-frame deadline is its period (100 ms)
  buffers: 4                   # camera frame buffers

sim:                           # the software-in-the-loop Bumblebee2 (docs/simulator.md)
  seed: 1
  route_seed: 1
  frames: 3000                 # 1200 m at 0.4 m per frame: several loops on a 4 x 3 block grid
  metres_per_frame: 0.4
  corner_radius_m: 10.0
  repeated_fraction: 0.25      # a quarter of the facades copy one of 4 look-alike textures
  repeated_textures: 4

camera:                        # the rectified stereo model (the simulator renders exactly this)
  width: 640
  height: 480
  focal: 500.0                 # Bumblebee2 BB2-03S2, 3.8 mm lens
  baseline: 0.12

decoder:
  # which byte of a 16-bit pixel is the left image
  order: "left_first"
  # none for grey models; rggb/grbg/gbrg/bggr for colour models
  bayer: "none"

features:                      # extractor: the default "own" (lcv's ORB), or "opencv" (cv::ORB)
  max_features: 500

place_recognition:
  stop_word_fraction: 0.1      # vocabulary: the bundled EuRoC tree unless `vocabulary:` is set

verification:
  # ratio 0.8, 80 bits, Sampson 1.4 px
  preset: "precision"

frame_store:
  capacity: 4000               # frames whose features (and stereo points) are kept: 32 kB each

guided_sampling:
  # the paper's setting 7 (BF; TS only), the library's default: the best worst case over routes
  # and K (docs/results.md "Choosing the default"); docs/demo_comparison.md compares the others
  setting: "7"
  pairs_per_frame: 5           # K
  candidates_per_frame: 50     # N_t
  window: 10                   # W
  inlier_threshold: 8          # TH (the paper's)
  minimum_travel_m: 100.0

map:
  min_inliers: 30              # verified loops enter the map with at least this many inliers
  metric_loops: 1              # relative poses from the stereo points
  loop_poses_per_frame: 2
  solve_stages: 10

budget:                        # per-stage budgets (ms); overruns are counted in report.json
  frame_ms: 25.0
