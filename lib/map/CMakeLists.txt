# lcv::map — the main map (MISSION.md pipeline step 7): the pose graph of odometry and verified
# loops, and its online form (a map thread re-optimising it beside the per-frame path, results
# published lock-free). Depends on core, geometry and pose_graph.
lcv_add_module(map
  SOURCES
    src/main_map.cpp
    src/loop_budget.cpp
    src/online_map.cpp
  PUBLIC_DEPENDS
    lcv::core
    lcv::geometry
    lcv::pose_graph)
