#include <gtest/gtest.h>

#include <cmath>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "lcv/evaluation/constraint_simulator.hpp"
#include "lcv/evaluation/route.hpp"
#include "test_data.hpp"

namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST(KittiRoute, ReadsTheGroundPlaneOfKitti00) {
  const std::string path = lcv::test::data_path("trajectories/KITTI_00_gt.txt");
  LCV_SKIP_IF_NO_DATA(path);
  const lcv::Result<lcv::Route> route = lcv::load_kitti_route(path);
  ASSERT_TRUE(route.ok()) << route.status().message();
  EXPECT_EQ(route->poses.size(), 4541U);
  EXPECT_EQ(route->name, "KITTI_00_gt");
  // 3.7 km (../shared/data/README.md); the second pose is 0.86 m ahead along z.
  EXPECT_NEAR(route->cumulative_distance().back(), 3722.3, 1.0);
  EXPECT_NEAR(route->poses[1].y(), 0.8586941, 1e-6);
  EXPECT_NEAR(route->poses[0].angle(), M_PI / 2, 1e-6);  // facing +z
}

TEST(KittiRoute, MalformedFilesNameLineAndField) {
  const std::string path = write_temp("bad_kitti.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 x\n");
  const lcv::Result<lcv::Route> route = lcv::load_kitti_route(path);
  ASSERT_FALSE(route.ok());
  EXPECT_EQ(route.status().code(), lcv::StatusCode::kParseError);
  EXPECT_EQ(std::string(route.status().message()),
            path + ": line 2: field 4 of 12: expected a number");
  const std::string long_line = write_temp("long_kitti.txt", "1 0 0 0 0 1 0 0 0 0 1 0 7\n");
  EXPECT_NE(std::string(lcv::load_kitti_route(long_line).status().message()).find("more than 12"),
            std::string::npos);
  EXPECT_EQ(lcv::load_kitti_route("/nonexistent.txt").status().code(), lcv::StatusCode::kNotFound);
  std::remove(path.c_str());
  std::remove(long_line.c_str());
}

TEST(CampusRoute, DeterministicWithLoops) {
  lcv::CampusRouteOptions options;
  options.frames = 6000;
  const lcv::Route a = lcv::campus_route(options);
  const lcv::Route b = lcv::campus_route(options);
  ASSERT_EQ(a.poses.size(), 6000U);
  for (std::size_t i = 0; i < a.poses.size(); i += 97) {
    ASSERT_EQ(a.poses[i].x(), b.poses[i].x());
    ASSERT_EQ(a.poses[i].y(), b.poses[i].y());
  }
  EXPECT_NEAR(a.cumulative_distance().back(), 6000 * 0.22, 2.0);
  lcv::ConstraintSimulator simulator;
  ASSERT_TRUE(simulator.init(a, lcv::SimulatorOptions()).ok());
  std::size_t with_partner = 0;
  for (std::uint32_t f = 0; f < 6000; ++f) {
    with_partner += simulator.has_loop_partner(f) ? 1U : 0U;
  }
  // Several loops: a good share of the frames revisit a place, but not all.
  EXPECT_GT(with_partner, 1000U);
  EXPECT_LT(with_partner, 5000U);
}

TEST(CampusRoute, RoundedCornersKeepTheStreetsAndTurnSmoothly) {
  for (const std::size_t frames : {20U, 260U, 3000U}) {
    lcv::CampusRouteOptions options;
    options.frames = frames;
    options.metres_per_frame = 0.4;
    options.corner_radius_m = 10.0;
    options.blocks_x = 2;
    options.blocks_y = 2;
    const lcv::Route route = lcv::campus_route(options);
    ASSERT_EQ(route.poses.size(), frames);      // also without a corner (20 frames: one street)
    const double max_turn = 0.4 / 10.0 + 1e-9;  // rad per frame on a 10 m arc
    for (std::size_t f = 1; f < frames; ++f) {
      const lcv::SE2& a = route.poses[f - 1];
      const lcv::SE2& b = route.poses[f];
      const double step = (b.translation() - a.translation()).norm();
      EXPECT_LE(step, 0.4 + 1e-9) << f;
      EXPECT_GE(step, 0.4 * 0.99) << f;  // a chord of a 10 m arc is barely shorter
      EXPECT_LE(std::fabs(lcv::SE2::normalize_angle(b.angle() - a.angle())), max_turn) << f;
      // On a street centre line (x or y a multiple of 60 m) or on a corner arc within 10 m of
      // an intersection.
      const double dx = std::fabs(std::remainder(b.translation().x(), 60.0));
      const double dy = std::fabs(std::remainder(b.translation().y(), 60.0));
      EXPECT_TRUE(std::min(dx, dy) < 1e-6 || std::max(dx, dy) <= 10.0 + 1e-6) << f;
    }
  }
}

TEST(ConstraintSimulator, CandidatesOracleAndOdometryBehaveAsDocumented) {
  lcv::CampusRouteOptions route_options;
  route_options.frames = 6000;
  const lcv::Route route = lcv::campus_route(route_options);
  lcv::ConstraintSimulator simulator;
  const lcv::SimulatorOptions options;
  ASSERT_TRUE(simulator.init(route, options).ok());
  std::vector<lcv::RetrievalCandidate> candidates;
  std::size_t true_candidates = 0, total = 0, true_matched = 0, true_pairs = 0;
  std::size_t false_matched = 0, false_pairs = 0, beyond_horizon = 0;
  lcv::SE2 pose;
  for (std::uint32_t frame = 0; frame < 6000; ++frame) {
    pose = frame == 0 ? lcv::SE2() : pose.compose(simulator.odometry(frame));
    simulator.candidates(frame, &candidates);
    for (std::size_t n = 0; n < candidates.size(); ++n) {
      const lcv::RetrievalCandidate& c = candidates[n];
      ASSERT_LT(c.frame, frame);
      ASSERT_GE(simulator.travelled(frame) - simulator.travelled(c.frame), 100.0);
      if (n > 0) {
        ASSERT_GE(candidates[n - 1].score, c.score);  // best first
      }
      const bool loop = simulator.is_loop(frame, c.frame);
      const lcv::VerificationResult result = simulator.verify(frame, c.frame);
      // The frame store's horizon: the oracle holds the last frame_store_capacity frames.
      ASSERT_EQ(result.available, c.frame + options.frame_store_capacity > frame);
      if (!result.available) {
        ++beyond_horizon;
        continue;
      }
      // Deterministic per pair.
      ASSERT_EQ(simulator.verify(frame, c.frame).inliers, result.inliers);
      (loop ? true_pairs : false_pairs) += 1;
      if (result.inliers >= 8) {
        (loop ? true_matched : false_matched) += 1;
      }
      true_candidates += loop ? 1U : 0U;
      ++total;
    }
    if (frame > 800) {  // 100 m of travel (0.22 m per frame) and 50 eligible frames lie behind
      ASSERT_EQ(candidates.size(), 50U);
    }
  }
  EXPECT_GT(beyond_horizon, 1000U);  // 2000 frames beyond the 4000 held propose older ones
  // Retrieval proposes true revisits among many distractors.
  const double true_share = static_cast<double>(true_candidates) / static_cast<double>(total);
  EXPECT_GT(true_share, 0.01);
  EXPECT_LT(true_share, 0.2);
  // The oracle: most true pairs pass TH = 8, some different-place pairs do too (imperfect).
  EXPECT_GT(static_cast<double>(true_matched) / static_cast<double>(true_pairs), 0.6);
  const double false_rate = static_cast<double>(false_matched) / static_cast<double>(false_pairs);
  EXPECT_GT(false_rate, 0.01);
  EXPECT_LT(false_rate, 0.2);
  // Odometry drifts by a few % of the distance travelled.
  const double drift = (pose.translation() - route.poses.back().translation()).norm();
  const double travelled = simulator.travelled(5999);
  EXPECT_GT(drift / travelled, 0.005);
  EXPECT_LT(drift / travelled, 0.2);
}

TEST(ConstraintSimulator, TheFrameStoreHorizonFollowsTheLatestFrameDriven) {
  lcv::CampusRouteOptions route_options;
  route_options.frames = 400;
  const lcv::Route route = lcv::campus_route(route_options);
  for (const std::size_t capacity : {std::size_t{0}, std::size_t{100}}) {
    lcv::ConstraintSimulator simulator;
    lcv::SimulatorOptions options;
    options.frame_store_capacity = capacity;
    ASSERT_TRUE(simulator.init(route, options).ok());
    std::vector<lcv::RetrievalCandidate> candidates;
    for (std::uint32_t frame = 0; frame <= 300; ++frame) {
      (void)simulator.odometry(frame);
      simulator.candidates(frame, &candidates);
    }
    // Frames (300 - 100, 300] are held with a capacity of 100; every frame without a horizon.
    EXPECT_EQ(simulator.verify(300, 201).available, true);
    EXPECT_EQ(simulator.verify(300, 200).available, capacity == 0);
    EXPECT_EQ(simulator.verify(250, 150).available, capacity == 0);
    EXPECT_EQ(simulator.verify(399, 10).available, capacity == 0);
    EXPECT_FALSE(simulator.verify(400, 10).available);  // outside the route
  }
}

namespace {

// Drives the simulator over `route` and returns, for every frame with a true earlier pass, whether
// retrieval proposed a frame of it (a candidate that is a true loop of the frame).
std::vector<int> pass_detections(const lcv::Route& route, const lcv::SimulatorOptions& options) {
  lcv::ConstraintSimulator simulator;
  EXPECT_TRUE(simulator.init(route, options).ok());
  std::vector<int> detected;
  std::vector<lcv::RetrievalCandidate> candidates;
  for (std::uint32_t frame = 0; frame < route.poses.size(); ++frame) {
    (void)simulator.odometry(frame);
    simulator.candidates(frame, &candidates);
    if (!simulator.has_loop_partner(frame) || frame == 0) {
      detected.push_back(-1);
      continue;
    }
    int hit = 0;
    for (const lcv::RetrievalCandidate& c : candidates) {
      hit |= simulator.is_loop(frame, c.frame) ? 1 : 0;
    }
    detected.push_back(hit);
  }
  return detected;
}

// Mean length of the runs of misses (0) between frames with a pass (-1 ends a run), and the
// fraction of such frames detected.
std::pair<double, double> miss_runs(const std::vector<int>& detected) {
  std::size_t runs = 0, misses = 0, hits = 0, run = 0;
  for (const int d : detected) {
    if (d == 0) {
      ++misses;
      ++run;
      continue;
    }
    hits += d == 1 ? 1U : 0U;
    runs += run > 0 ? 1U : 0U;
    run = 0;
  }
  runs += run > 0 ? 1U : 0U;
  return {runs > 0 ? static_cast<double>(misses) / static_cast<double>(runs) : 0.0,
          static_cast<double>(hits) / static_cast<double>(hits + misses)};
}

// Out along a straight street (x = 0.5 m per frame, heading 0) and back 3 m to the side.
lcv::Route out_and_back(int frames_each_way) {
  lcv::Route route;
  route.name = "out-and-back";
  for (int f = 0; f < frames_each_way; ++f) {
    route.poses.emplace_back(0.5 * f, 0.0, 0.0);
  }
  for (int f = 0; f < frames_each_way; ++f) {
    route.poses.emplace_back(0.5 * (frames_each_way - 1 - f), 3.0, 3.14159265358979323846);
  }
  return route;
}

lcv::SimulatorOptions without_realism() {
  lcv::SimulatorOptions options;
  options.correlated_misses = false;
  options.view_direction = false;
  options.measured_false_inliers = false;
  return options;
}

}  // namespace

TEST(ConstraintSimulatorRealism, MissesComeInRunsOfTheConfiguredMeanLength) {
  // 1.5 km out along a straight street and back: every frame of the way back has exactly one
  // earlier pass (about 40 frames within 10 m); 3 candidates a frame, no look-alikes, so that a
  // distractor rarely lands in the pass (3 x 40 of 3000 frames).
  const lcv::Route route = out_and_back(3000);
  lcv::SimulatorOptions options = without_realism();
  options.revisit_detection_probability = 0.6;
  options.candidates_per_frame = 3;
  options.lookalike_fraction = 0.0;
  const auto [independent_run, independent_rate] = miss_runs(pass_detections(route, options));
  options.correlated_misses = true;
  options.revisit_miss_run_frames = 10.0;
  const auto [correlated_run, correlated_rate] = miss_runs(pass_detections(route, options));
  std::printf("miss runs: independent %.2f frames (detected %.3f), correlated %.2f (%.3f)\n",
              independent_run, independent_rate, correlated_run, correlated_rate);
  // Independent misses at p = 0.6 last 1 / 0.6 = 1.7 frames; the chain's 10 (8.3 measured: a
  // distractor in the pass, 4 % a frame, cuts a run), at the same marginal detection rate.
  EXPECT_LT(independent_run, 2.2);
  EXPECT_GT(correlated_run, 7.0);
  EXPECT_LT(correlated_run, 12.0);
  EXPECT_NEAR(independent_rate, 0.6, 0.05);
  EXPECT_NEAR(correlated_rate, 0.6, 0.08);
  // A mean miss run that p cannot give (hit runs shorter than one frame) is refused.
  options.revisit_detection_probability = 0.2;
  options.revisit_miss_run_frames = 1.0;
  lcv::ConstraintSimulator simulator;
  EXPECT_FALSE(simulator.init(route, options).ok());
}

TEST(ConstraintSimulatorRealism, ViewOverlapFollowsTheHeadingDifference) {
  lcv::Route route;
  route.name = "headings";
  const double degree = 3.14159265358979323846 / 180.0;
  for (const double heading : {0.0, 20.0, 50.0, 75.0, 120.0, 180.0, -170.0, 350.0}) {
    route.poses.emplace_back(0.0, static_cast<double>(route.poses.size()), heading * degree);
  }
  lcv::ConstraintSimulator simulator;
  lcv::SimulatorOptions options;  // full overlap up to 25 deg, none from 75 deg
  ASSERT_TRUE(simulator.init(route, options).ok());
  EXPECT_DOUBLE_EQ(simulator.view_overlap(0, 1), 1.0);
  EXPECT_NEAR(simulator.view_overlap(0, 2), 0.5, 1e-12);
  EXPECT_NEAR(simulator.view_overlap(0, 3), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(simulator.view_overlap(0, 4), 0.0);
  EXPECT_DOUBLE_EQ(simulator.view_overlap(5, 6), 1.0);    // 180 and -170 deg: 10 deg apart
  EXPECT_DOUBLE_EQ(simulator.view_overlap(0, 7), 1.0);    // 0 and 350 deg: 10 deg apart
  EXPECT_NEAR(simulator.view_overlap(2, 7), 0.3, 1e-12);  // 60 deg
  options.view_direction = false;
  ASSERT_TRUE(simulator.init(route, options).ok());
  EXPECT_DOUBLE_EQ(simulator.view_overlap(0, 5), 1.0);
  options.view_direction = true;
  options.view_no_overlap_deg = 20.0;  // below the full-overlap angle
  EXPECT_FALSE(simulator.init(route, options).ok());
}

TEST(ConstraintSimulatorRealism, OppositeRevisitsVerifyAsDifferentPlaces) {
  // Every frame of the way back is a true revisit seen in the opposite direction.
  const lcv::Route route = out_and_back(600);
  for (const bool view_direction : {false, true}) {
    lcv::SimulatorOptions options;
    options.view_direction = view_direction;
    options.frame_store_capacity = 0;
    lcv::ConstraintSimulator simulator;
    ASSERT_TRUE(simulator.init(route, options).ok());
    std::size_t pairs = 0, passed = 0;
    for (std::uint32_t frame = 700; frame < 1200; frame += 2) {
      const auto back = static_cast<std::uint32_t>(1199 - frame);  // the same place on the way out
      ASSERT_TRUE(simulator.is_loop(frame, back));
      const lcv::VerificationResult r = simulator.verify(frame, back);
      ASSERT_TRUE(r.available);
      ++pairs;
      passed += r.inliers >= 8 ? 1U : 0U;
    }
    const double rate = static_cast<double>(passed) / static_cast<double>(pairs);
    if (view_direction) {
      // As a different place of the measured table: 18 of its 101 percentiles reach 8.
      EXPECT_LT(rate, 0.3) << pairs;
    } else {
      EXPECT_GT(rate, 0.6) << pairs;  // the former oracle: distance only
    }
  }
}

TEST(ConstraintSimulatorRealism, DifferentPlacesDrawTheMeasuredPercentiles) {
  lcv::CampusRouteOptions route_options;
  route_options.frames = 3000;
  const lcv::Route route = lcv::campus_route(route_options);
  for (const bool measured : {true, false}) {
    lcv::SimulatorOptions options;
    options.measured_false_inliers = measured;
    options.lookalike_fraction = 0.0;
    options.frame_store_capacity = 0;
    lcv::ConstraintSimulator simulator;
    ASSERT_TRUE(simulator.init(route, options).ok());
    double sum = 0.0;
    std::size_t pairs = 0, at_least_8 = 0, above_table = 0;
    for (std::uint32_t query = 1500; query < 3000; query += 3) {
      for (std::uint32_t match = 0; match < 1400; match += 97) {
        if (simulator.true_distance(query, match) < 30.0) {
          continue;
        }
        const std::uint32_t inliers = simulator.verify(query, match).inliers;
        sum += inliers;
        ++pairs;
        at_least_8 += inliers >= 8 ? 1U : 0U;
        above_table += inliers > 22 ? 1U : 0U;
      }
    }
    const double mean = sum / static_cast<double>(pairs);
    const double rate = static_cast<double>(at_least_8) / static_cast<double>(pairs);
    if (measured) {
      EXPECT_NEAR(mean, 3.57, 0.3) << pairs;  // the table's mean (rtabmap_samples)
      EXPECT_NEAR(rate, 18.0 / 101.0, 0.03);
      EXPECT_EQ(above_table, 0U);  // never beyond the largest measured value
    } else {
      EXPECT_NEAR(mean, 2.5, 0.3) << pairs;  // floor of an exponential of mean 3
      EXPECT_NEAR(rate, std::exp(-8.0 / 3.0), 0.02);
    }
  }
}
