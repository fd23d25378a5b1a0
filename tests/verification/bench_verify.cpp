// lcv_bench_verify: lcv's pair verifier against OpenCV's path on the same ORB features of the real
// image pairs (euroc_loop_pairs: 2 loop + 4 different-place pairs; rtabmap_samples: the 228
// ground-truth loops + 228 drawn non-loop pairs), in the same run:
//   ours          HammingMatcher (mutual check) + FundamentalRansac (fixed iterations), the
//                 defaults; also the precision-oriented preset (ratio test 0.8) for comparison
//   opencv_ransac BFMatcher(NORM_HAMMING, crossCheck) + findFundamentalMat(FM_RANSAC, 2 px, 0.99)
//   opencv_magsac same matches + findFundamentalMat(USAC_MAGSAC, 2 px, 0.99)
// Per pair each path runs kRepetitions times and its time is the fastest run (the content-dependent
// cost, without preemption by other processes on this shared machine); the slowest single run of
// all is printed too. Decisions: matched iff inliers >= TH = 8. Also: ORB extraction time per
// frame and stereo VO time per frame on euroc_micro. Last line: one JSON object.
// `lcv_bench_verify --sweep` prints precision and recall at TH = 8 over a grid of verifier options
// instead (the search behind the defaults, docs/vision.md).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>

#include "allocation_guard.hpp"
#include "lcv/core/opencv_runtime.hpp"
#include "lcv/features/frame_store.hpp"
#include "lcv/features/orb_extractor.hpp"
#include "lcv/verification/pair_verifier.hpp"
#include "real_images.hpp"
#if defined(LCV_BENCH_HAS_ODOMETRY)
#include "lcv/capture/calibration.hpp"
#include "lcv/capture/rectification.hpp"
#include "lcv/odometry/stereo_odometry.hpp"
#endif

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kRepetitions = 3;
constexpr std::uint32_t kThreshold = 8;

double elapsed_ms(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double median(std::vector<double> values) {
  if (values.empty()) {
    return 0.0;
  }
  std::sort(values.begin(), values.end());
  const std::size_t middle = values.size() / 2;
  return values.size() % 2 == 1 ? values[middle] : 0.5 * (values[middle - 1] + values[middle]);
}
double maximum(const std::vector<double>& values) {
  return values.empty() ? 0.0 : *std::max_element(values.begin(), values.end());
}

using BenchPair = lcv::test::VerificationPair;

struct PathStats {
  std::vector<double> ms;
  std::vector<double> match_ms;
  double slowest_single_ms = 0.0;
  std::vector<int> inliers;
  std::size_t true_positives = 0, false_positives = 0, positives = 0;
  void decide(int inlier_count, bool loop) {
    inliers.push_back(inlier_count);
    const bool matched = inlier_count >= static_cast<int>(kThreshold);
    positives += loop ? 1U : 0U;
    true_positives += (matched && loop) ? 1U : 0U;
    false_positives += (matched && !loop) ? 1U : 0U;
  }
  [[nodiscard]] double precision() const {
    const std::size_t accepted = true_positives + false_positives;
    return accepted == 0 ? 1.0
                         : static_cast<double>(true_positives) / static_cast<double>(accepted);
  }
  [[nodiscard]] double recall() const {
    return positives == 0 ? 0.0
                          : static_cast<double>(true_positives) / static_cast<double>(positives);
  }
};

cv::Mat descriptor_matrix(const lcv::FrameFeatures& features) {
  cv::Mat matrix(static_cast<int>(features.count), lcv::Descriptor256::kBytes, CV_8UC1);
  for (std::uint32_t i = 0; i < features.count; ++i) {
    std::memcpy(matrix.ptr(static_cast<int>(i)), features.descriptors[i].words,
                lcv::Descriptor256::kBytes);
  }
  return matrix;
}

#if defined(LCV_BENCH_HAS_ODOMETRY)
// Rectification and stereo VO over euroc_micro's 95 frames; times per frame.
void lcv_bench_vo(double* vo_ms_median, double* vo_ms_max, double* rectify_ms_median,
                  std::size_t* frames, std::size_t* valid) {
  const std::string folder = lcv::test::data_path("images/euroc_micro/");
  lcv::StereoCalibration calibration;
  lcv::StereoRectifier rectifier;
  if (!lcv::load_euroc_stereo(folder + "cam0/sensor.yaml", folder + "cam1/sensor.yaml",
                              &calibration)
           .ok() ||
      !rectifier.init(calibration).ok()) {
    std::printf("euroc_micro not usable under %s: VO not measured\n", folder.c_str());
    return;
  }
  const lcv::RectifiedStereoCamera& r = rectifier.camera();
  lcv::StereoOdometry odometry;
  if (!odometry
           .init({r.width, r.height, r.focal, r.center_x, r.center_y, r.baseline},
                 lcv::StereoOdometryOptions{})
           .ok()) {
    return;
  }
  std::ifstream csv(folder + "cam0/data.csv");
  std::string line;
  cv::Mat left(480, 752, CV_8UC1), right(480, 752, CV_8UC1), left_out, right_out;
  if (!rectifier.allocate_output(&left_out).ok() || !rectifier.allocate_output(&right_out).ok()) {
    return;
  }
  std::vector<double> vo_ms, rectify_ms;
  while (std::getline(csv, line)) {
    if (line.empty() || line[0] == '#' || line.find(',') == std::string::npos) {
      continue;
    }
    std::string name = line.substr(line.find(',') + 1);
    while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) {
      name.pop_back();
    }
    if (!lcv::read_pgm_into((folder + "cam0/data/" + name).c_str(), left).ok() ||
        !lcv::read_pgm_into((folder + "cam1/data/" + name).c_str(), right).ok()) {
      continue;
    }
    auto start = Clock::now();
    if (!rectifier.rectify(left, right, left_out, right_out).ok()) {
      continue;
    }
    rectify_ms.push_back(elapsed_ms(start));
    start = Clock::now();
    const lcv::OdometryResult result = odometry.process(left_out, right_out);
    vo_ms.push_back(elapsed_ms(start));
    ++*frames;
    *valid += result.valid ? 1U : 0U;
  }
  *vo_ms_median = median(vo_ms);
  *vo_ms_max = maximum(vo_ms);
  *rectify_ms_median = median(rectify_ms);
}
#endif

}  // namespace

int main(int argc, char** argv) {
  lcv::use_single_threaded_opencv();
  const bool sweep = argc > 1 && std::strcmp(argv[1], "--sweep") == 0;
  const std::string euroc = lcv::test::data_path("images/euroc_loop_pairs/");
  const std::string rtabmap = lcv::test::data_path("images/rtabmap_samples/");
  if (!lcv::test::file_exists(euroc + "left_img_0.pgm") ||
      !lcv::test::file_exists(rtabmap + "loops_groundtruth.csv")) {
    std::printf("lcv_bench_verify: real images not found under %s\n", LCV_DATA_DIR);
    std::printf("{\"error\": \"data not found\"}\n");
    return 1;
  }

  lcv::OrbExtractor extractor;
  lcv::FrameStore store;
  lcv::FeatureSet features;
  if (!extractor.init(lcv::OrbOptions{}).ok() || !store.init(200, 500).ok() ||
      !features.init(500).ok()) {
    std::printf("{\"error\": \"init failed\"}\n");
    return 1;
  }
  // Frames 0..3: EuRoC loop pairs; 100 + k: rtabmap image k.
  std::vector<double> extraction_ms_euroc;
  std::vector<double> extraction_ms_rtabmap;
  auto add_frame = [&](const std::string& path, lcv::FrameIndex frame, std::vector<double>* times) {
    const cv::Mat image = lcv::test::load_grey(path);
    if (image.empty()) {
      return false;
    }
    const auto start = Clock::now();
    const lcv::Status status = extractor.extract(image, &features);
    times->push_back(elapsed_ms(start));
    return status.ok() && store.store(frame, features.view()).ok();
  };
  for (int k = 0; k < 4; ++k) {
    if (!add_frame(euroc + "left_img_" + std::to_string(k) + ".pgm",
                   static_cast<lcv::FrameIndex>(k), &extraction_ms_euroc)) {
      return 1;
    }
  }
  for (int k = 1; k <= lcv::test::kVerificationRtabmapImages; ++k) {
    if (!add_frame(rtabmap + std::to_string(k) + ".pgm", static_cast<lcv::FrameIndex>(100 + k),
                   &extraction_ms_rtabmap)) {
      return 1;
    }
  }

  const std::vector<BenchPair> pairs = lcv::test::verification_pairs(rtabmap);

  if (sweep) {
    // --sweep: precision and recall at TH = 8 of our verifier over a grid of its options (the
    // search behind the default, docs/vision.md); no timing, no OpenCV.
    std::printf("%6s %6s %8s %6s %5s | %9s %6s | %4s %4s\n", "ratio", "maxd", "sampson", "iters",
                "cap", "precision", "recall", "TP", "FP");
    for (const float ratio : {0.8F, 0.9F, 0.95F, 1.0F}) {
      for (const std::uint32_t max_distance : {64U, 80U, 128U, 256U}) {
        for (const float sampson : {1.0F, 1.4F, 2.0F, 2.5F, 3.0F, 4.0F}) {
          for (const std::uint32_t iterations : {128U, 256U, 512U}) {
            lcv::PairVerifierOptions options;
            options.matching.ratio = ratio;
            options.matching.max_distance = max_distance;
            options.ransac.sampson_threshold = sampson;
            options.ransac.iterations = iterations;
            lcv::PairVerifier candidate;
            if (!candidate.init(&store, options).ok()) {
              return 1;
            }
            PathStats stats;
            for (const BenchPair& pair : pairs) {
              stats.decide(static_cast<int>(candidate.verify(pair.query, pair.match).inliers),
                           pair.loop);
            }
            std::printf("%6.2f %6u %8.1f %6u %5u | %9.4f %6.4f | %4zu %4zu\n",
                        static_cast<double>(ratio), max_distance, static_cast<double>(sampson),
                        iterations, options.max_ransac_points, stats.precision(), stats.recall(),
                        stats.true_positives, stats.false_positives);
            std::fflush(stdout);
          }
        }
      }
    }
    return 0;
  }

  lcv::PairVerifier verifier;
  if (!verifier.init(&store, lcv::PairVerifierOptions{}).ok()) {
    return 1;
  }
  // A second configuration of ours, the precision-oriented one (ratio test 0.8, Sampson 1.4 px):
  // the other end of the trade-off, for comparison.
  const lcv::PairVerifierOptions precision_options = lcv::PairVerifierOptions::precision_oriented();
  lcv::PairVerifier precision_verifier;
  if (!precision_verifier.init(&store, precision_options).ok()) {
    return 1;
  }
  PathStats precision_oriented;
  struct Timed {
    double ms;
    int matches, query_features, match_features;
  };
  std::vector<Timed> ours_slowest;
  PathStats ours;
  PathStats ransac;
  PathStats magsac;
  std::size_t agreements = 0;
  std::size_t agreements_magsac = 0;
  std::uint64_t our_allocations = 0;
  std::uint64_t our_calls = 0;
  std::vector<cv::DMatch> matches;
  std::vector<cv::Point2f> first;
  std::vector<cv::Point2f> second;
  std::vector<unsigned char> mask;
  std::printf("%-12s %5s | %-22s | %-22s | %-22s\n", "pair", "loop", "ours ms/matches/inl",
              "opencv ransac ms/m/inl", "opencv magsac ms/inl");
  for (const BenchPair& pair : pairs) {
    // Ours.
    double best_ms = 1e9;
    lcv::VerificationResult result;
    for (int r = 0; r < kRepetitions; ++r) {
      const lcv::test::AllocationGuard guard;
      const auto start = Clock::now();
      result = verifier.verify(pair.query, pair.match);
      const double ms = elapsed_ms(start);
      our_allocations += guard.allocations();
      ++our_calls;
      best_ms = std::min(best_ms, ms);
      ours.slowest_single_ms = std::max(ours.slowest_single_ms, ms);
    }
    ours.ms.push_back(best_ms);
    ours_slowest.push_back({best_ms, static_cast<int>(result.matches),
                            static_cast<int>(store.find(pair.query).count),
                            static_cast<int>(store.find(pair.match).count)});
    {
      const auto start = Clock::now();
      const lcv::VerificationResult other = precision_verifier.verify(pair.query, pair.match);
      precision_oriented.ms.push_back(elapsed_ms(start));
      precision_oriented.decide(static_cast<int>(other.inliers), pair.loop);
    }
    ours.decide(static_cast<int>(result.inliers), pair.loop);

    // OpenCV: cross-checked brute force + RANSAC, and + MAGSAC, on the same features.
    const lcv::FrameFeatures query = store.find(pair.query);
    const lcv::FrameFeatures match = store.find(pair.match);
    const cv::Mat query_descriptors = descriptor_matrix(query);
    const cv::Mat match_descriptors = descriptor_matrix(match);
    double best_match_ms = 1e9;
    double best_ransac_ms = 1e9;
    double best_magsac_ms = 1e9;
    int ransac_inliers = 0;
    int magsac_inliers = 0;
    for (int r = 0; r < kRepetitions; ++r) {
      auto start = Clock::now();
      matches.clear();
      if (query.count > 0 && match.count > 0) {
        cv::BFMatcher(cv::NORM_HAMMING, true).match(query_descriptors, match_descriptors, matches);
      }
      first.clear();
      second.clear();
      for (const cv::DMatch& m : matches) {
        first.emplace_back(query.keypoints[m.queryIdx].x, query.keypoints[m.queryIdx].y);
        second.emplace_back(match.keypoints[m.trainIdx].x, match.keypoints[m.trainIdx].y);
      }
      const double match_ms = elapsed_ms(start);
      best_match_ms = std::min(best_match_ms, match_ms);
      start = Clock::now();
      ransac_inliers = 0;
      if (first.size() >= 8) {
        const cv::Mat f = cv::findFundamentalMat(first, second, cv::FM_RANSAC, 2.0, 0.99, mask);
        ransac_inliers = f.empty() ? 0 : cv::countNonZero(mask);
      }
      const double ransac_ms = elapsed_ms(start) + match_ms;
      best_ransac_ms = std::min(best_ransac_ms, ransac_ms);
      ransac.slowest_single_ms = std::max(ransac.slowest_single_ms, ransac_ms);
      start = Clock::now();
      magsac_inliers = 0;
      if (first.size() >= 8) {
        const cv::Mat f = cv::findFundamentalMat(first, second, cv::USAC_MAGSAC, 2.0, 0.99, mask);
        magsac_inliers = f.empty() ? 0 : cv::countNonZero(mask);
      }
      const double magsac_ms = elapsed_ms(start) + match_ms;
      best_magsac_ms = std::min(best_magsac_ms, magsac_ms);
      magsac.slowest_single_ms = std::max(magsac.slowest_single_ms, magsac_ms);
    }
    ransac.ms.push_back(best_ransac_ms);
    ransac.match_ms.push_back(best_match_ms);
    magsac.ms.push_back(best_magsac_ms);
    ransac.decide(ransac_inliers, pair.loop);
    magsac.decide(magsac_inliers, pair.loop);
    const bool our_decision = result.inliers >= kThreshold;
    agreements += (our_decision == (ransac_inliers >= static_cast<int>(kThreshold))) ? 1U : 0U;
    agreements_magsac +=
        (our_decision == (magsac_inliers >= static_cast<int>(kThreshold))) ? 1U : 0U;
    if (pair.name != "rtabmap") {
      std::printf("%-12s %5s | %6.3f %4u %4u        | %6.3f %4zu %4d        | %6.3f %4d\n",
                  pair.name.c_str(), pair.loop ? "yes" : "no", best_ms, result.matches,
                  result.inliers, best_ransac_ms, matches.size(), ransac_inliers, best_magsac_ms,
                  magsac_inliers);
    }
  }

  double vo_ms_median = -1.0;
  double vo_ms_max = -1.0;
  double rectify_ms_median = -1.0;
  std::size_t vo_frames = 0;
  std::size_t vo_valid = 0;
#if defined(LCV_BENCH_HAS_ODOMETRY)
  lcv_bench_vo(&vo_ms_median, &vo_ms_max, &rectify_ms_median, &vo_frames, &vo_valid);
#endif

  const std::size_t pair_count = pairs.size();
  const double decision_agreement =
      static_cast<double>(agreements) / static_cast<double>(pair_count);
  const double allocations_per_call =
      our_calls == 0 ? 0.0 : static_cast<double>(our_allocations) / static_cast<double>(our_calls);
  const double ours_median = median(ours.ms);
  const double ours_max = maximum(ours.ms);
  const double ransac_median = median(ransac.ms);
  const double magsac_median = median(magsac.ms);
  const double features_median = median(extraction_ms_euroc);
  const auto rtabmap_loops =
      static_cast<std::size_t>(std::count_if(pairs.begin(), pairs.end(), [](const BenchPair& pair) {
        return pair.loop && pair.name == "rtabmap";
      }));
  std::printf(
      "\npairs %zu (euroc 6, rtabmap %zu loops + %zu non-loops), %d runs per pair, fastest kept\n",
      pair_count, rtabmap_loops, pair_count - 6U - rtabmap_loops, kRepetitions);
  std::printf(
      "ours          median %.3f ms  max %.3f ms  max/median %.2f  slowest single run %.3f ms\n",
      ours_median, ours_max, ours_max / ours_median, ours.slowest_single_ms);
  std::sort(ours_slowest.begin(), ours_slowest.end(),
            [](const Timed& a, const Timed& b) { return a.ms > b.ms; });
  std::printf("ours slowest pairs (ms/matches/features):");
  for (std::size_t k = 0; k < std::min<std::size_t>(5, ours_slowest.size()); ++k) {
    std::printf(" %.3f/%d/%d+%d", ours_slowest[k].ms, ours_slowest[k].matches,
                ours_slowest[k].query_features, ours_slowest[k].match_features);
  }
  std::printf("; fastest: %.3f/%d/%d+%d\n", ours_slowest.back().ms, ours_slowest.back().matches,
              ours_slowest.back().query_features, ours_slowest.back().match_features);
  std::printf(
      "opencv ransac median %.3f ms  max %.3f ms  (matching alone median %.3f ms)  slowest single "
      "run %.3f ms\n",
      ransac_median, maximum(ransac.ms), median(ransac.match_ms), ransac.slowest_single_ms);
  std::printf("opencv magsac median %.3f ms  max %.3f ms\n", magsac_median, maximum(magsac.ms));
  std::printf("speed-up vs opencv ransac: median %.1fx, worst case %.1fx\n",
              ransac_median / ours_median, maximum(ransac.ms) / ours_max);
  std::printf(
      "TH = %u: ours precision %.3f recall %.3f | opencv ransac precision %.3f recall %.3f | "
      "opencv magsac precision %.3f recall %.3f\n",
      kThreshold, ours.precision(), ours.recall(), ransac.precision(), ransac.recall(),
      magsac.precision(), magsac.recall());
  std::printf(
      "ours precision-oriented (ratio 0.8, Sampson 1.4 px): precision %.3f recall %.3f, median "
      "%.3f ms\n",
      precision_oriented.precision(), precision_oriented.recall(), median(precision_oriented.ms));
  std::printf("decision agreement with opencv ransac %.3f, with magsac %.3f\n", decision_agreement,
              static_cast<double>(agreements_magsac) / static_cast<double>(pair_count));
  std::printf("allocations per verify call %.3f (%llu calls)\n", allocations_per_call,
              static_cast<unsigned long long>(our_calls));
  std::printf(
      "ORB extraction per frame: euroc 752x480 median %.2f ms max %.2f ms; rtabmap 512x384 median "
      "%.2f ms\n",
      features_median, maximum(extraction_ms_euroc), median(extraction_ms_rtabmap));
  std::printf(
      "stereo VO per frame incl. ORB on both images (euroc_micro, %zu frames, %zu valid incl. the "
      "first): median %.2f ms max %.2f ms; rectification of both images median %.2f ms\n",
      vo_frames, vo_valid, vo_ms_median, vo_ms_max, rectify_ms_median);
  std::printf(
      "{\"pairs\": %zu, \"ours_ms_median\": %.4f, \"ours_ms_max\": %.4f, "
      "\"opencv_ransac_ms_median\": %.4f, \"opencv_ransac_ms_max\": %.4f, "
      "\"opencv_magsac_ms_median\": %.4f, \"opencv_magsac_ms_max\": %.4f, "
      "\"speedup_median\": %.2f, \"precision_ours\": %.4f, \"recall_ours\": %.4f, "
      "\"precision_opencv\": %.4f, \"recall_opencv\": %.4f, \"precision_magsac\": %.4f, "
      "\"recall_magsac\": %.4f, \"decision_agreement\": %.4f, \"allocations_per_call\": %.3f, "
      "\"features_ms_median\": %.3f, \"vo_ms_median\": %.3f, \"vo_ms_max\": %.3f, "
      "\"rectify_ms_median\": %.3f, \"vo_frames\": %zu, \"vo_valid_frames\": %zu, "
      "\"precision_ours_precision_oriented\": %.4f, \"recall_ours_precision_oriented\": %.4f}\n",
      pair_count, ours_median, ours_max, ransac_median, maximum(ransac.ms), magsac_median,
      maximum(magsac.ms), ransac_median / ours_median, ours.precision(), ours.recall(),
      ransac.precision(), ransac.recall(), magsac.precision(), magsac.recall(), decision_agreement,
      allocations_per_call, features_median, vo_ms_median, vo_ms_max, rectify_ms_median, vo_frames,
      vo_valid, precision_oriented.precision(), precision_oriented.recall());
  return 0;
}
