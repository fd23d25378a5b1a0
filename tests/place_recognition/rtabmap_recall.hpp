// The recall@N protocol on rtabmap_samples, shared by the test and lcv_bench_retrieval: images are
// added to the database in order; image q first queries the images 1..q-1 (without the
// kExcludeRecent newest ones); a query with ground-truth matches counts at N when one of them is
// among its top N results. The features: OrbExtractor with `orb` (default: the pipeline's).
#pragma once

#include <cstdint>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>

#include "allocation_guard.hpp"
#include "lcv/capture/pgm.hpp"
#include "lcv/features/orb_extractor.hpp"
#include "lcv/place_recognition/database.hpp"
#include "lcv/place_recognition/vocabulary.hpp"

namespace lcv::test {

struct RecallFigures {
  std::uint32_t queries = 0;  ///< images with at least one ground-truth match
  double recall_at_1 = 0.0;
  double recall_at_5 = 0.0;
  double recall_at_10 = 0.0;
  double recall_at_50 = 0.0;
  std::uint64_t allocations = 0;  ///< heap allocations inside transform + query + add
};

inline constexpr int kRtabmapImages = 84;
/// The newest frames a query leaves out (neighbours in time see the same view).
inline constexpr std::uint32_t kRtabmapExcludeRecent = 10;

inline Status rtabmap_recall(const std::string& folder, const Vocabulary& vocabulary,
                             RecallFigures* figures, double stop_word_fraction = 1.0,
                             const OrbOptions& orb = OrbOptions{}) {
  std::map<int, std::set<int>> matches;
  std::ifstream csv(folder + "loops_groundtruth.csv");
  std::string line;
  while (std::getline(csv, line)) {
    if (line.empty() || line[0] == '#') {
      continue;
    }
    std::istringstream fields(line);
    int query = 0;
    int match = 0;
    char comma = 0;
    if (fields >> query >> comma >> match) {
      matches[query].insert(match);
    }
  }
  OrbExtractor extractor;
  LCV_RETURN_IF_ERROR(extractor.init(orb));
  const std::uint32_t max_features = extractor.options().max_features;
  FeatureSet features;
  LCV_RETURN_IF_ERROR(features.init(max_features));
  BowVector bow;
  LCV_RETURN_IF_ERROR(bow.init(max_features));
  Database database;
  DatabaseOptions options;
  options.max_frames = kRtabmapImages;
  options.max_entries_per_frame = max_features;
  LCV_RETURN_IF_ERROR(database.init(options, vocabulary.word_count()));
  QueryResult results[50];
  QueryOptions query;
  query.max_results = 50;
  query.exclude_recent_frames = kRtabmapExcludeRecent;
  query.stop_word_fraction = stop_word_fraction;
  std::uint32_t hits[4] = {0, 0, 0, 0};
  const std::uint32_t ranks[4] = {1, 5, 10, 50};
  cv::Mat image;
  *figures = RecallFigures{};
  for (int q = 1; q <= kRtabmapImages; ++q) {
    const std::string path = folder + std::to_string(q) + ".pgm";
    LCV_RETURN_IF_ERROR(read_pgm(path.c_str(), &image));
    LCV_RETURN_IF_ERROR(extractor.extract(image, &features));
    AllocationGuard guard;
    LCV_RETURN_IF_ERROR(vocabulary.transform(features.descriptors(), features.count(), &bow));
    std::uint32_t count = 0;
    LCV_RETURN_IF_ERROR(database.query(bow, query, results, 50, &count));
    LCV_RETURN_IF_ERROR(database.add(static_cast<FrameIndex>(q), bow));
    figures->allocations += guard.allocations();
    const auto truth = matches.find(q);
    if (truth == matches.end()) {
      continue;
    }
    ++figures->queries;
    for (int r = 0; r < 4; ++r) {
      for (std::uint32_t i = 0; i < count && i < ranks[r]; ++i) {
        if (truth->second.count(static_cast<int>(results[i].frame)) > 0) {
          ++hits[r];
          break;
        }
      }
    }
  }
  if (figures->queries == 0) {
    return Status::error(StatusCode::kNotFound, "%sloops_groundtruth.csv: no loop queries",
                         folder.c_str());
  }
  const double queries = figures->queries;
  figures->recall_at_1 = hits[0] / queries;
  figures->recall_at_5 = hits[1] / queries;
  figures->recall_at_10 = hits[2] / queries;
  figures->recall_at_50 = hits[3] / queries;
  return Status();
}

}  // namespace lcv::test
