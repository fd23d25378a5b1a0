%YAML:1.0
# lcv_bench_wcet's default configuration: the capacities and settings of the shipped campus demo
# (firmware_demo/config/campus.yaml; its demo: and sim: sections belong to the demo, not to the
# pipeline) with the changes a worst case needs, each said below. The benchmark also switches
# stop words off (place_recognition.stop_word_fraction 1: every posting of every query word is
# read) and takes its camera size from here (tests/pipeline/wcet_inputs.hpp).

camera:
  width: 640
  height: 480
  focal: 500.0
  baseline: 0.12

features:
  max_features: 500            # campus (candidate_features: the default 1500)

verification:
  preset: "precision"

frame_store:
  capacity: 4000               # campus

place_recognition:
  # campus default 10000. Here the frame store's 4000, so that every candidate the database
  # returns can still be verified (with 10000, most candidates of a full database are older than
  # the frame store: their verification is "unavailable", cheaper, and not a worst case). A
  # 10000-frame database reads 2.5x the postings per query: the place_recognition row scales so.
  max_frames: 4000
  stop_word_fraction: 1.0

guided_sampling:
  setting: "7"                 # campus
  pairs_per_frame: 5           # K
  candidates_per_frame: 50     # N_t
  window: 10                   # W
  inlier_threshold: 8
  minimum_travel_m: 100.0
  # campus default 2 500 000 (50 000 frames of N_t): not full within a 20 000-frame run. Here
  # 2000 frames of N_t, so that the ring wraps after about 2800 frames and every stored
  # constraint (query at most 2000 frames old, match at most 4000 more) is in the frame store.
  constraint_capacity: 100000

map:
  min_inliers: 30
  metric_loops: 1
  loop_poses_per_frame: 2
  solve_stages: 10
  # campus default 4000: the loop budget (lcv/map/loop_budget.hpp) keeps 0.27 loops a frame once
  # its bucket is empty. Here none, so that every loop enters until the map is full.
  loop_burst: 0
  # campus (defaults): max_loops 20000 (full after about 11 000 frames at 2 loops per frame),
  # max_windows 6000 (60 000 frames at W = 10)

budget:
  frame_ms: 25.0
