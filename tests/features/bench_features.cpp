// lcv_bench_features: lcv's own ORB (FastOrbExtractor) against cv::ORB (+ the same grid bucketing),
// same counts and pyramid (OrbOptions{}: 500 features, 8 levels of 1.2), in one run:
//   - ms per image (median, p99, max) on the 95 + 95 EuRoC 752x480 images of euroc_micro (cam0 and
//     cam1) and on rendered 640x480 campus frames (left and right, keys with the suffix _640);
//   - heap allocations per call (AllocationGuard);
//   - repeatability between the stereo views and between consecutive views: the fraction of the
//     features of the first image that are fundamental-matrix RANSAC inliers (2 px) of the mutual
//     ratio-0.8 descriptor matches with the second image.
//   - the downstream effect, each stage run once with ours and once with OpenCV's features: stereo
//     VO drift over the first 600 frames of the simulated campus route (KITTI segment metric),
//     PairVerifier precision / recall at TH = 8 on lcv_bench_verify's real pairs, and rtabmap
//     retrieval recall@1 / @5 with a vocabulary trained in the same run on that extractor's
//     descriptors of euroc_micro (the bundled vocabulary's shape).
// Each image is extracted kPasses times (the times are per call), by both extractors interleaved
// call by call (the ratio of the two is measured in the same moments). The `ms` figures are the
// calling thread's CPU time (CLOCK_THREAD_CPUTIME_ID: on this shared machine preemption by other
// processes is not the extractor's cost); the wall-clock figures are printed beside them (`wall_ms`
// keys). Run pinned: `taskset -c 1 build/host/bin/lcv_bench_features`. Last line: one JSON object.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "allocation_guard.hpp"
#include "lcv/capture/pgm.hpp"
#include "lcv/evaluation/metrics.hpp"
#include "lcv/features/fast_orb.hpp"
#include "lcv/features/frame_store.hpp"
#include "lcv/features/hamming_matcher.hpp"
#include "lcv/features/orb_extractor.hpp"
#include "lcv/odometry/stereo_odometry.hpp"
#include "lcv/pipeline/pipeline_config.hpp"
#include "lcv/place_recognition/vocabulary.hpp"
#include "lcv/verification/pair_verifier.hpp"
#include "real_images.hpp"
#include "rtabmap_recall.hpp"
#if defined(LCV_BENCH_HAS_SIM)
#include "lcv/capture/stereo_decoder.hpp"
#include "lcv/port/sim_camera.hpp"
#endif

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kPasses = 3;
constexpr int kCampusFrames = 100;
// The own extractor's OrbOptions::angle_bins (`--angle-bins N`; the default's otherwise).
std::uint32_t g_angle_bins = lcv::OrbOptions{}.angle_bins;
constexpr std::uint64_t kVerifySeeds = 20;  // other RANSAC seeds for the verification spread
constexpr int kVoFrames = 600;  // 240 m of the demo route: KITTI segments of 100 and 200 m

struct StereoImages {
  std::vector<cv::Mat> left;
  std::vector<cv::Mat> right;
};

struct Timing {
  double p50 = 0.0;
  double p99 = 0.0;
  double max = 0.0;
};

Timing summarise(std::vector<double> ms) {
  Timing timing;
  if (ms.empty()) {
    return timing;
  }
  std::sort(ms.begin(), ms.end());
  timing.p50 = ms[ms.size() / 2];
  timing.p99 = ms[std::min(ms.size() - 1, (ms.size() * 99) / 100)];
  timing.max = ms.back();
  return timing;
}

bool load_euroc(StereoImages* images) {
  const std::string root = std::string(LCV_DATA_DIR) + "/images/euroc_micro/";
  for (const char* camera : {"cam0", "cam1"}) {
    std::ifstream csv(root + camera + "/data.csv");
    std::string line;
    while (std::getline(csv, line)) {
      if (line.empty() || line[0] == '#') {
        continue;
      }
      const std::size_t comma = line.find(',');
      std::string name = line.substr(comma + 1);
      while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) {
        name.pop_back();
      }
      // The excerpt holds PGM conversions of the PNG files.
      const std::size_t dot = name.rfind('.');
      if (dot != std::string::npos) {
        name = name.substr(0, dot) + ".pgm";
      }
      cv::Mat image;
      if (!lcv::read_pgm((root + camera + "/data/" + name).c_str(), &image).ok()) {
        continue;
      }
      (std::string(camera) == "cam0" ? images->left : images->right).push_back(image);
    }
  }
  return !images->left.empty() && images->left.size() == images->right.size();
}

#if defined(LCV_BENCH_HAS_SIM)
bool render_campus(StereoImages* images) {
  lcv::port::SimOptions options;
  options.route.frames = 3 * kCampusFrames;
  lcv::port::SimCamera camera(options);
  lcv::port::CameraOptions camera_options;
  camera_options.width = 640;
  camera_options.height = 480;
  camera_options.buffer_count = 4;
  if (!camera.open(camera_options).ok()) {
    return false;
  }
  lcv::StereoDecoder decoder;
  if (!decoder.init(lcv::StereoDecoderOptions{}).ok()) {
    return false;
  }
  for (int i = 0; i < kCampusFrames; ++i) {
    camera.seek(static_cast<std::uint64_t>(3 * i));
    lcv::port::CameraFrame frame;
    cv::Mat left;
    cv::Mat right;
    if (!decoder.allocate_output(&left).ok() || !decoder.allocate_output(&right).ok() ||
        !camera.acquire(&frame, 0).ok() || !decoder.decode(frame.raw, left, right).ok() ||
        !camera.release(frame).ok()) {
      return false;
    }
    images->left.push_back(left);
    images->right.push_back(right);
  }
  return true;
}
#endif

// Fraction of a's features that are F-RANSAC inliers of the mutual ratio matches with b.
double repeatability(const lcv::FeatureSet& a, const lcv::FeatureSet& b,
                     lcv::HammingMatcher* matcher, std::vector<lcv::DescriptorMatch>* found) {
  if (a.count() == 0) {
    return 0.0;
  }
  const std::uint32_t count =
      matcher->match(a.descriptors(), a.count(), b.descriptors(), b.count(), found->data());
  if (count < 8) {
    return 0.0;
  }
  std::vector<cv::Point2f> pa;
  std::vector<cv::Point2f> pb;
  for (std::uint32_t m = 0; m < count; ++m) {
    const lcv::Keypoint& ka = a.keypoints()[(*found)[m].first];
    const lcv::Keypoint& kb = b.keypoints()[(*found)[m].second];
    pa.emplace_back(ka.x, ka.y);
    pb.emplace_back(kb.x, kb.y);
  }
  cv::setRNGSeed(1);
  std::vector<std::uint8_t> mask;
  cv::findFundamentalMat(pa, pb, cv::FM_RANSAC, 2.0, 0.999, 2000, mask);
  return static_cast<double>(std::count(mask.begin(), mask.end(), 1)) /
         static_cast<double>(a.count());
}

double thread_cpu_ms() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) * 1e3 + static_cast<double>(now.tv_nsec) * 1e-6;
}

struct Result {
  Timing timing;
  Timing wall;
  /// Per image the fastest of its kPasses extractions (the image's cost without the VM's
  /// interruptions, which reach single calls), summarised over the images.
  Timing best_pass;
  double allocations_per_call = 0.0;
  double max_allocations = 0.0;
  double features = 0.0;
  double repeat_stereo = 0.0;
  double repeat_consecutive = 0.0;
};

// One extractor's state in an interleaved timing run.
struct Timed {
  lcv::OrbExtractor extractor;
  std::vector<lcv::FeatureSet> left;
  std::vector<lcv::FeatureSet> right;
  std::vector<double> ms;
  std::vector<double> wall_ms;
  std::uint64_t allocations = 0;
  std::uint64_t most_allocations = 0;
  std::uint64_t calls = 0;
  double features = 0.0;
};

// The options every part of the bench gives an extractor (the defaults, and `--angle-bins`).
lcv::OrbOptions extractor_options(lcv::OrbImplementation implementation) {
  lcv::OrbOptions options;
  options.implementation = implementation;
  options.angle_bins = g_angle_bins;
  return options;
}

bool init_timed(const StereoImages& images, lcv::OrbImplementation implementation, Timed* timed) {
  lcv::OrbOptions options = extractor_options(implementation);
  options.max_image_width = static_cast<std::uint32_t>(images.left[0].cols);
  options.max_image_height = static_cast<std::uint32_t>(images.left[0].rows);
  if (!timed->extractor.init(options).ok()) {
    std::fprintf(stderr, "extractor init failed\n");
    return false;
  }
  const std::size_t frames = images.left.size();
  timed->left.resize(frames);
  timed->right.resize(frames);
  for (std::size_t i = 0; i < frames; ++i) {
    if (!timed->left[i].init(options.max_features).ok() ||
        !timed->right[i].init(options.max_features).ok()) {
      return false;
    }
  }
  // Warm-up (OpenCV's vectors reach their size).
  (void)timed->extractor.extract(images.left[0], &timed->left[0]);
  return true;
}

void time_one(const cv::Mat& image, lcv::FeatureSet* set, Timed* timed) {
  const lcv::test::AllocationGuard guard;
  const Clock::time_point start = Clock::now();
  const double cpu_start = thread_cpu_ms();
  const lcv::Status status = timed->extractor.extract(image, set);
  const double cpu = thread_cpu_ms() - cpu_start;
  const double elapsed = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  if (!status.ok()) {
    std::fprintf(stderr, "extract failed: %s\n", status.message());
  }
  timed->allocations += guard.allocations();
  timed->most_allocations = std::max<std::uint64_t>(timed->most_allocations, guard.allocations());
  ++timed->calls;
  timed->ms.push_back(cpu);
  timed->wall_ms.push_back(elapsed);
  timed->features += set->count();
}

Result summarise_timed(const Timed& timed) {
  Result result;
  result.timing = summarise(timed.ms);
  // timed.ms is pass-major: pass p, image i, side s at p * images + 2 i + s.
  const std::size_t images = 2 * timed.left.size();
  if (images > 0 && timed.ms.size() == images * kPasses) {
    std::vector<double> best(timed.ms.begin(),
                             timed.ms.begin() + static_cast<std::ptrdiff_t>(images));
    for (std::size_t k = images; k < timed.ms.size(); ++k) {
      best[k % images] = std::min(best[k % images], timed.ms[k]);
    }
    result.best_pass = summarise(best);
  }
  result.wall = summarise(timed.wall_ms);
  const double calls = static_cast<double>(std::max<std::uint64_t>(timed.calls, 1));
  result.allocations_per_call = static_cast<double>(timed.allocations) / calls;
  result.max_allocations = static_cast<double>(timed.most_allocations);
  result.features = timed.features / calls;
  lcv::HammingMatcher matcher;
  const std::uint32_t max_features = lcv::OrbOptions{}.max_features;
  if (!matcher.init(max_features, lcv::HammingMatchOptions{}).ok()) {
    return result;
  }
  std::vector<lcv::DescriptorMatch> found(max_features);
  const std::size_t frames = timed.left.size();
  double stereo = 0.0;
  double consecutive = 0.0;
  for (std::size_t i = 0; i < frames; ++i) {
    stereo += repeatability(timed.left[i], timed.right[i], &matcher, &found);
    if (i + 1 < frames) {
      consecutive += repeatability(timed.left[i], timed.left[i + 1], &matcher, &found);
    }
  }
  result.repeat_stereo = stereo / static_cast<double>(frames);
  result.repeat_consecutive = consecutive / static_cast<double>(frames - 1);
  return result;
}

// Times both extractors on the same images, interleaved call by call (each image is extracted by
// one and then at once by the other, the order alternating), so that the VM's speed drifting
// during the run reaches both figures alike: the ratio of the two is measured in the same moments.
bool run(const StereoImages& images, Result* own, Result* opencv) {
  Timed timed[2];
  if (!init_timed(images, lcv::OrbImplementation::kOwn, &timed[0]) ||
      !init_timed(images, lcv::OrbImplementation::kOpenCv, &timed[1])) {
    return false;
  }
  std::size_t call = 0;
  for (int pass = 0; pass < kPasses; ++pass) {
    for (std::size_t i = 0; i < images.left.size(); ++i) {
      for (int side = 0; side < 2; ++side, ++call) {
        const cv::Mat& image = side == 0 ? images.left[i] : images.right[i];
        for (int k = 0; k < 2; ++k) {
          const int which = (static_cast<int>(call % 2U) + k) % 2;
          Timed* t = &timed[which];
          time_one(image, side == 0 ? &t->left[i] : &t->right[i], t);
        }
      }
    }
  }
  *own = summarise_timed(timed[0]);
  *opencv = summarise_timed(timed[1]);
  return true;
}

// The downstream effect of the features: the same stage with ours and with OpenCV's.
struct Downstream {
  double vo_drift_pct = -1.0;  ///< KITTI segment metric on the simulated campus (-1: not run)
  double vo_drift_deg_per_m = -1.0;
  double vo_valid_fraction = 0.0;
  double verify_precision = 0.0;
  double verify_recall = 0.0;
  double verify_recall_seeds_mean = 0.0;  ///< over kVerifySeeds other RANSAC seeds
  double verify_recall_seeds_sd = 0.0;
  double verify_recall_seeds_min = 0.0;
  double verify_recall_seeds_max = 0.0;
  double verify_precision_seeds_mean = 0.0;
  double verify_precision_seeds_sd = 0.0;
  double verify_precision_oriented = 0.0;  ///< PairVerifierOptions::precision_oriented()
  double verify_recall_oriented = 0.0;
  double loop_inliers_seeds_mean = 0.0;     ///< inliers per loop pair, over the kVerifySeeds runs
  double loop_inliers_oriented_mean = 0.0;  ///< the same in the precision-oriented setting
  double retrieval_recall_at_1 = 0.0;
  double retrieval_recall_at_5 = 0.0;
};

// Precision and recall at TH = 8 of PairVerifier (the defaults, as lcv_bench_verify's "ours") on
// lcv_bench_verify's pairs: the 2 loop and 4 different-place euroc_loop_pairs pairs, the 228
// ground-truth rtabmap_samples loops and 228 drawn non-loops.
bool verify_quality(lcv::OrbImplementation implementation, Downstream* out) {
  const std::string euroc = lcv::test::data_path("images/euroc_loop_pairs/");
  const std::string rtabmap = lcv::test::data_path("images/rtabmap_samples/");
  lcv::OrbExtractor extractor;
  lcv::FrameStore store;
  lcv::FeatureSet features;
  if (!extractor.init(extractor_options(implementation)).ok() || !store.init(200, 500).ok() ||
      !features.init(500).ok()) {
    return false;
  }
  auto add = [&](const std::string& path, lcv::FrameIndex frame) {
    const cv::Mat image = lcv::test::load_grey(path);
    return !image.empty() && extractor.extract(image, &features).ok() &&
           store.store(frame, features.view()).ok();
  };
  for (int k = 0; k < 4; ++k) {
    if (!add(euroc + "left_img_" + std::to_string(k) + ".pgm", static_cast<lcv::FrameIndex>(k))) {
      return false;
    }
  }
  for (int k = 1; k <= lcv::test::kVerificationRtabmapImages; ++k) {
    if (!add(rtabmap + std::to_string(k) + ".pgm", static_cast<lcv::FrameIndex>(100 + k))) {
      return false;
    }
  }
  const std::vector<lcv::test::VerificationPair> pairs = lcv::test::verification_pairs(rtabmap);
  // Precision and recall at TH = 8 of one verifier configuration.
  // `loop_inliers` (may be null) receives the mean inlier count of the loop pairs.
  auto measure = [&](const lcv::PairVerifierOptions& options, double* precision, double* recall,
                     double* loop_inliers) {
    lcv::PairVerifier verifier;
    if (!verifier.init(&store, options).ok()) {
      return false;
    }
    std::size_t true_positives = 0;
    std::size_t false_positives = 0;
    std::size_t positives = 0;
    std::size_t inliers = 0;
    for (const lcv::test::VerificationPair& pair : pairs) {
      const std::uint32_t found = verifier.verify(pair.query, pair.match).inliers;
      const bool matched = found >= 8;
      positives += pair.loop ? 1U : 0U;
      inliers += pair.loop ? found : 0U;
      true_positives += matched && pair.loop ? 1U : 0U;
      false_positives += matched && !pair.loop ? 1U : 0U;
    }
    const std::size_t accepted = true_positives + false_positives;
    *precision =
        accepted > 0 ? static_cast<double>(true_positives) / static_cast<double>(accepted) : 0.0;
    *recall =
        positives > 0 ? static_cast<double>(true_positives) / static_cast<double>(positives) : 0.0;
    if (loop_inliers != nullptr) {
      *loop_inliers =
          positives > 0 ? static_cast<double>(inliers) / static_cast<double>(positives) : 0.0;
    }
    return true;
  };
  // The figures of the target: PairVerifierOptions{} as shipped (its RANSAC seed included).
  if (!measure(lcv::PairVerifierOptions{}, &out->verify_precision, &out->verify_recall, nullptr)) {
    return false;
  }
  // How much of a difference between two extractors one RANSAC seed can make: the same pairs
  // with kVerifySeeds other seeds (a loop pair near TH = 8 passes with some seeds, not others).
  std::vector<double> recalls;
  std::vector<double> precisions;
  for (std::uint64_t k = 1; k <= kVerifySeeds; ++k) {
    lcv::PairVerifierOptions options;
    options.seed = 0x9e3779b97f4a7c15ULL * k;
    double precision = 0.0;
    double recall = 0.0;
    double loop_inliers = 0.0;
    if (!measure(options, &precision, &recall, &loop_inliers)) {
      return false;
    }
    out->loop_inliers_seeds_mean += loop_inliers / static_cast<double>(kVerifySeeds);
    recalls.push_back(recall);
    precisions.push_back(precision);
  }
  auto mean_sd = [](const std::vector<double>& values, double* mean, double* sd) {
    double sum = 0.0;
    for (const double v : values) {
      sum += v;
    }
    *mean = sum / static_cast<double>(values.size());
    double squares = 0.0;
    for (const double v : values) {
      squares += (v - *mean) * (v - *mean);
    }
    *sd = values.size() > 1 ? std::sqrt(squares / static_cast<double>(values.size() - 1)) : 0.0;
  };
  mean_sd(recalls, &out->verify_recall_seeds_mean, &out->verify_recall_seeds_sd);
  mean_sd(precisions, &out->verify_precision_seeds_mean, &out->verify_precision_seeds_sd);
  out->verify_recall_seeds_min = *std::min_element(recalls.begin(), recalls.end());
  out->verify_recall_seeds_max = *std::max_element(recalls.begin(), recalls.end());
  // The precision-oriented setting (ratio test, tighter distance and Sampson threshold), whose
  // inlier counts follow the true matches more closely.
  if (!measure(lcv::PairVerifierOptions::precision_oriented(), &out->verify_precision_oriented,
               &out->verify_recall_oriented, &out->loop_inliers_oriented_mean)) {
    return false;
  }
  return true;
}

// rtabmap_samples recall@1 / @5 (the protocol of lcv_bench_retrieval, stop words off) with a
// vocabulary trained in this run on this extractor's descriptors of the euroc_micro images
// (branching 10, depth 4, seed 1: the bundled vocabulary's shape), so that each extractor is
// retrieved with a vocabulary of its own descriptors.
bool retrieval_quality(lcv::OrbImplementation implementation, const StereoImages& training,
                       Downstream* out) {
  lcv::OrbExtractor extractor;
  lcv::FeatureSet features;
  const lcv::OrbOptions options = extractor_options(implementation);
  if (!extractor.init(options).ok() || !features.init(options.max_features).ok()) {
    return false;
  }
  std::vector<lcv::Descriptor256> descriptors;
  std::vector<std::size_t> offsets{0};
  for (const std::vector<cv::Mat>* side : {&training.left, &training.right}) {
    for (const cv::Mat& image : *side) {
      if (!extractor.extract(image, &features).ok()) {
        return false;
      }
      descriptors.insert(descriptors.end(), features.descriptors(),
                         features.descriptors() + features.count());
      offsets.push_back(descriptors.size());
    }
  }
  lcv::Vocabulary vocabulary;
  lcv::VocabularyOptions vocabulary_options;
  vocabulary_options.branching = 10;
  vocabulary_options.depth = 4;
  vocabulary_options.seed = 1;
  if (!vocabulary
           .train(
               lcv::VocabularyTrainingData{descriptors.data(), descriptors.size(), offsets.data(),
                                           static_cast<std::uint32_t>(offsets.size() - 1U)},
               vocabulary_options)
           .ok()) {
    return false;
  }
  lcv::test::RecallFigures figures;
  if (!lcv::test::rtabmap_recall(lcv::test::data_path("images/rtabmap_samples/"), vocabulary,
                                 &figures, 1.0, options)
           .ok()) {
    return false;
  }
  out->retrieval_recall_at_1 = figures.recall_at_1;
  out->retrieval_recall_at_5 = figures.recall_at_5;
  return true;
}

#if defined(LCV_BENCH_HAS_SIM)
// Stereo VO drift over the first `frames` frames of the demo's campus route (every frame, the
// pipeline's odometry options and camera), in the KITTI benchmark's segment metric against the
// simulator's true poses.
bool vo_drift(lcv::OrbImplementation implementation, int frames, Downstream* out) {
  lcv::port::SimOptions sim;
  sim.route.frames = static_cast<std::uint32_t>(frames);
  lcv::port::SimCamera camera(sim);
  lcv::port::CameraOptions camera_options;
  camera_options.width = 640;
  camera_options.height = 480;
  camera_options.buffer_count = 4;
  lcv::StereoDecoder decoder;
  cv::Mat left;
  cv::Mat right;
  if (!camera.open(camera_options).ok() || !decoder.init(lcv::StereoDecoderOptions{}).ok() ||
      !decoder.allocate_output(&left).ok() || !decoder.allocate_output(&right).ok()) {
    return false;
  }
  const lcv::port::SimCameraModel model = camera.camera_model();
  const lcv::StereoCameraModel stereo{model.width,    model.height,   model.focal,
                                      model.center_x, model.center_y, model.baseline};
  lcv::StereoOdometryOptions options = lcv::PipelineConfig{}.odometry;
  options.features.implementation = implementation;
  options.features.angle_bins = g_angle_bins;
  lcv::StereoOdometry odometry;
  if (!odometry.init(stereo, options).ok()) {
    return false;
  }
  std::vector<lcv::SE2> truth;
  std::vector<lcv::SE2> estimate;
  lcv::SE2 pose;
  int valid = 0;
  for (int t = 0; t < frames; ++t) {
    lcv::port::CameraFrame frame;
    if (!camera.acquire(&frame, 0).ok() || !decoder.decode(frame.raw, left, right).ok()) {
      return false;
    }
    const lcv::GroundTruthPose true_pose = frame.raw.ground_truth;
    if (!camera.release(frame).ok()) {
      return false;
    }
    const lcv::OdometryResult result = odometry.process(left, right);
    if (t > 0) {
      pose = pose * lcv::planar_motion(result.motion);  // as the pipeline composes it
      valid += result.valid ? 1 : 0;
    }
    truth.emplace_back(true_pose.x, true_pose.y, true_pose.yaw);
    estimate.push_back(pose);
  }
  const lcv::OdometryDrift drift = lcv::odometry_drift(truth, estimate);
  out->vo_drift_pct = drift.translation_percent;
  out->vo_drift_deg_per_m = drift.rotation_deg_per_m;
  out->vo_valid_fraction = static_cast<double>(valid) / static_cast<double>(frames - 1);
  return drift.segments > 0;
}
#endif

void print(const char* set, const char* name, const Result& r) {
  std::printf(
      "%-7s %-7s cpu ms p50 %6.3f p99 %6.3f max %6.3f | best of passes p50 %6.3f max %6.3f | wall "
      "ms p50 %6.3f p99 %6.3f max %6.3f | "
      "features %5.1f | allocations/call %6.1f (max %4.0f) | repeatability stereo %.3f "
      "consecutive %.3f\n",
      set, name, r.timing.p50, r.timing.p99, r.timing.max, r.best_pass.p50, r.best_pass.max,
      r.wall.p50, r.wall.p99, r.wall.max, r.features, r.allocations_per_call, r.max_allocations,
      r.repeat_stereo, r.repeat_consecutive);
}

void add_json(std::ostringstream* json, const char* suffix, const Result& own,
              const Result& opencv) {
  char buffer[1536];
  std::snprintf(buffer, sizeof(buffer),
                "\"ours_ms_p50%s\": %.3f, \"ours_ms_p99%s\": %.3f, \"ours_ms_max%s\": %.3f, "
                "\"opencv_ms_p50%s\": %.3f, \"opencv_ms_p99%s\": %.3f, \"opencv_ms_max%s\": "
                "%.3f, \"repeatability_stereo_ours%s\": %.3f, "
                "\"repeatability_stereo_opencv%s\": %.3f, "
                "\"repeatability_consecutive_ours%s\": %.3f, "
                "\"repeatability_consecutive_opencv%s\": %.3f, \"ours_wall_ms_p50%s\": %.3f, "
                "\"ours_wall_ms_p99%s\": %.3f, \"opencv_wall_ms_p50%s\": %.3f, "
                "\"opencv_wall_ms_p99%s\": %.3f, \"opencv_over_ours_ms_p99%s\": %.2f, "
                "\"ours_image_ms_p50%s\": %.3f, \"ours_image_ms_max%s\": %.3f, ",
                suffix, own.timing.p50, suffix, own.timing.p99, suffix, own.timing.max, suffix,
                opencv.timing.p50, suffix, opencv.timing.p99, suffix, opencv.timing.max, suffix,
                own.repeat_stereo, suffix, opencv.repeat_stereo, suffix, own.repeat_consecutive,
                suffix, opencv.repeat_consecutive, suffix, own.wall.p50, suffix, own.wall.p99,
                suffix, opencv.wall.p50, suffix, opencv.wall.p99, suffix,
                own.timing.p99 > 0.0 ? opencv.timing.p99 / own.timing.p99 : 0.0, suffix,
                own.best_pass.p50, suffix, own.best_pass.max);
  *json << buffer;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--angle-bins" && i + 1 < argc) {
      const unsigned long bins = std::strtoul(argv[++i], nullptr, 10);
      if (bins == 0 || bins > lcv::FastOrbExtractor::kMaxAngleBins ||
          lcv::FastOrbExtractor::kMaxAngleBins % bins != 0) {
        std::fprintf(stderr, "lcv_bench_features: --angle-bins %s must divide 360\n", argv[i]);
        return 2;
      }
      g_angle_bins = static_cast<std::uint32_t>(bins);
    } else {
      std::fprintf(stderr, "usage: lcv_bench_features [--angle-bins N]\n");
      return 2;
    }
  }
  if (g_angle_bins != lcv::OrbOptions{}.angle_bins) {
    std::printf("own extractor: angle_bins %u\n", g_angle_bins);
  }
  StereoImages euroc;
  if (!load_euroc(&euroc)) {
    std::fprintf(stderr, "euroc_micro not found under %s\n", LCV_DATA_DIR);
    return 1;
  }
  std::printf("EuRoC: %zu stereo frames %dx%d, %d passes\n", euroc.left.size(), euroc.left[0].cols,
              euroc.left[0].rows, kPasses);
  Result own;
  Result opencv;
  if (!run(euroc, &own, &opencv)) {
    return 1;
  }
  print("euroc", "own", own);
  print("euroc", "opencv", opencv);
  std::ostringstream json;
  json << "{";
  add_json(&json, "", own, opencv);
#if defined(LCV_BENCH_HAS_SIM)
  StereoImages campus;
  if (render_campus(&campus)) {
    std::printf("campus: %zu rendered stereo frames 640x480\n", campus.left.size());
    Result own_640;
    Result opencv_640;
    if (!run(campus, &own_640, &opencv_640)) {
      return 1;
    }
    print("campus", "own", own_640);
    print("campus", "opencv", opencv_640);
    add_json(&json, "_640", own_640, opencv_640);
  }
#endif
  // Downstream: the same stages with each extractor's features.
  Downstream ours;
  Downstream theirs;
  for (const auto& [implementation, out] :
       {std::pair<lcv::OrbImplementation, Downstream*>{lcv::OrbImplementation::kOwn, &ours},
        std::pair<lcv::OrbImplementation, Downstream*>{lcv::OrbImplementation::kOpenCv, &theirs}}) {
    if (!verify_quality(implementation, out)) {
      std::fprintf(stderr, "verification pairs not found under %s\n", LCV_DATA_DIR);
    }
    if (!retrieval_quality(implementation, euroc, out)) {
      std::fprintf(stderr, "retrieval: rtabmap_samples not found under %s\n", LCV_DATA_DIR);
    }
#if defined(LCV_BENCH_HAS_SIM)
    if (!vo_drift(implementation, kVoFrames, out)) {
      std::fprintf(stderr, "VO drift: the simulated run failed\n");
    }
#endif
  }
  for (const auto& [name, d] : {std::pair<const char*, const Downstream*>{"own", &ours},
                                std::pair<const char*, const Downstream*>{"opencv", &theirs}}) {
    std::printf(
        "downstream %-6s VO drift (campus, %d frames) %.3f %% %.5f deg/m (valid %.3f) | verify "
        "precision %.4f recall %.4f | retrieval recall@1 %.3f @5 %.3f\n",
        name, kVoFrames, d->vo_drift_pct, d->vo_drift_deg_per_m, d->vo_valid_fraction,
        d->verify_precision, d->verify_recall, d->retrieval_recall_at_1, d->retrieval_recall_at_5);
    std::printf(
        "downstream %-6s verify over %d other RANSAC seeds: recall %.4f +- %.4f (min %.4f max "
        "%.4f), precision %.4f +- %.4f, inliers per loop pair %.1f | precision-oriented setting: "
        "precision %.4f recall %.4f, inliers per loop pair %.1f\n",
        name, static_cast<int>(kVerifySeeds), d->verify_recall_seeds_mean,
        d->verify_recall_seeds_sd, d->verify_recall_seeds_min, d->verify_recall_seeds_max,
        d->verify_precision_seeds_mean, d->verify_precision_seeds_sd, d->loop_inliers_seeds_mean,
        d->verify_precision_oriented, d->verify_recall_oriented, d->loop_inliers_oriented_mean);
  }
  char seeds[512];
  std::snprintf(seeds, sizeof(seeds),
                "\"verify_recall_seeds_mean_ours\": %.4f, \"verify_recall_seeds_mean_opencv\": "
                "%.4f, \"verify_recall_seeds_sd_ours\": %.4f, \"verify_recall_seeds_sd_opencv\": "
                "%.4f, \"verify_precision_oriented_ours\": %.4f, "
                "\"verify_precision_oriented_opencv\": %.4f, \"verify_recall_oriented_ours\": "
                "%.4f, \"verify_recall_oriented_opencv\": %.4f, ",
                ours.verify_recall_seeds_mean, theirs.verify_recall_seeds_mean,
                ours.verify_recall_seeds_sd, theirs.verify_recall_seeds_sd,
                ours.verify_precision_oriented, theirs.verify_precision_oriented,
                ours.verify_recall_oriented, theirs.verify_recall_oriented);
  json << seeds;
  char buffer[1024];
  std::snprintf(buffer, sizeof(buffer),
                "\"allocations_per_call\": %.1f, \"opencv_allocations_per_call\": %.1f, "
                "\"vo_drift_ours_pct\": %.3f, \"vo_drift_opencv_pct\": %.3f, "
                "\"verify_recall_ours\": %.4f, \"verify_recall_opencv\": %.4f, "
                "\"verify_precision_ours\": %.4f, \"verify_precision_opencv\": %.4f, "
                "\"retrieval_recall_at_1_ours\": %.3f, \"retrieval_recall_at_1_opencv\": %.3f, "
                "\"retrieval_recall_at_5_ours\": %.3f, \"retrieval_recall_at_5_opencv\": %.3f}",
                own.allocations_per_call, opencv.allocations_per_call, ours.vo_drift_pct,
                theirs.vo_drift_pct, ours.verify_recall, theirs.verify_recall,
                ours.verify_precision, theirs.verify_precision, ours.retrieval_recall_at_1,
                theirs.retrieval_recall_at_1, ours.retrieval_recall_at_5,
                theirs.retrieval_recall_at_5);
  json << buffer;
  std::printf("%s\n", json.str().c_str());
  return 0;
}
