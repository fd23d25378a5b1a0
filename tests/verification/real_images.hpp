// Helpers of the verification tests and benchmark: the real images of ../shared/data/images.
#pragma once

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "lcv/capture/pgm.hpp"
#include "lcv/core/random.hpp"

namespace lcv::test {

inline std::string data_path(const std::string& relative) {
  return std::string(LCV_DATA_DIR) + "/" + relative;
}

inline bool file_exists(const std::string& path) {
  std::ifstream file(path);
  return file.good();
}

/// Reads a PGM through lcv's reader; an empty Mat when it fails (the message is printed).
inline cv::Mat load_grey(const std::string& path) {
  cv::Mat image;
  const Status status = read_pgm(path.c_str(), &image);
  if (!status.ok()) {
    std::fprintf(stderr, "%s\n", status.message());
    return cv::Mat();
  }
  return image;
}

/// 1-based (query, match) pairs of rtabmap_samples/loops_groundtruth.csv.
inline std::vector<std::pair<int, int>> load_rtabmap_loops(const std::string& path) {
  std::vector<std::pair<int, int>> loops;
  std::ifstream file(path);
  std::string line;
  while (std::getline(file, line)) {
    if (line.empty() || line[0] == '#') {
      continue;
    }
    std::istringstream fields(line);
    int query = 0;
    int match = 0;
    char comma = 0;
    if (fields >> query >> comma >> match) {
      loops.emplace_back(query, match);
    }
  }
  return loops;
}

/// Every non-loop pair of rtabmap_samples: pairs (q, m), q > m, that are at least kMinimumGap
/// frames apart (temporal neighbours overlap and are neither proposed nor scored, MISSION.md) and
/// whose match frame is more than kAmbiguousRadius frames from every ground-truth match of q (views
/// next to a true loop overlap partly; they are neither positives nor negatives).
inline std::vector<std::pair<int, int>> rtabmap_non_loop_pool(
    const std::vector<std::pair<int, int>>& loops, int image_count) {
  constexpr int kMinimumGap = 10;
  constexpr int kAmbiguousRadius = 3;
  std::set<std::pair<int, int>> excluded;
  for (const auto& [query, match] : loops) {
    for (int m = match - kAmbiguousRadius; m <= match + kAmbiguousRadius; ++m) {
      excluded.emplace(query, m);
    }
  }
  std::vector<std::pair<int, int>> candidates;
  for (int query = 1; query <= image_count; ++query) {
    for (int match = 1; match + kMinimumGap <= query; ++match) {
      if (excluded.count({query, match}) == 0) {
        candidates.emplace_back(query, match);
      }
    }
  }
  return candidates;
}

/// loops.size() pairs drawn without replacement from rtabmap_non_loop_pool (seeded).
inline std::vector<std::pair<int, int>> draw_rtabmap_non_loops(
    const std::vector<std::pair<int, int>>& loops, int image_count, std::uint64_t seed) {
  std::vector<std::pair<int, int>> candidates = rtabmap_non_loop_pool(loops, image_count);
  Pcg32 generator(seed, 1);
  std::vector<std::pair<int, int>> chosen;
  for (std::size_t k = 0; k < loops.size() && !candidates.empty(); ++k) {
    const auto pick = generator.uniform_below(static_cast<std::uint32_t>(candidates.size()));
    chosen.push_back(candidates[pick]);
    candidates[pick] = candidates.back();
    candidates.pop_back();
  }
  return chosen;
}

/// One pair of lcv_bench_verify's set; frames 0..3 are euroc_loop_pairs/left_img_k.pgm, frame
/// 100 + k is rtabmap_samples/k.pgm (k = 1..kVerificationRtabmapImages).
struct VerificationPair {
  std::uint64_t query;  ///< a lcv::FrameIndex
  std::uint64_t match;
  bool loop;
  std::string name;
};

inline constexpr int kVerificationRtabmapImages = 84;

/// lcv_bench_verify's 462 pairs: the 2 loop and 4 different-place euroc_loop_pairs pairs, the
/// ground-truth rtabmap_samples loops (`rtabmap_folder`/loops_groundtruth.csv) and as many
/// non-loop pairs drawn with seed 2024.
inline std::vector<VerificationPair> verification_pairs(const std::string& rtabmap_folder) {
  std::vector<VerificationPair> pairs = {{0, 1, true, "euroc(0,1)"},  {2, 3, true, "euroc(2,3)"},
                                         {0, 2, false, "euroc(0,2)"}, {0, 3, false, "euroc(0,3)"},
                                         {1, 2, false, "euroc(1,2)"}, {1, 3, false, "euroc(1,3)"}};
  const auto loops = load_rtabmap_loops(rtabmap_folder + "loops_groundtruth.csv");
  for (const auto& [query, match] : loops) {
    pairs.push_back({static_cast<std::uint64_t>(100 + query),
                     static_cast<std::uint64_t>(100 + match), true, "rtabmap"});
  }
  for (const auto& [query, match] :
       draw_rtabmap_non_loops(loops, kVerificationRtabmapImages, 2024)) {
    pairs.push_back({static_cast<std::uint64_t>(100 + query),
                     static_cast<std::uint64_t>(100 + match), false, "rtabmap"});
  }
  return pairs;
}

}  // namespace lcv::test
