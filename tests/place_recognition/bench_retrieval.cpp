// lcv_bench_retrieval: place-recognition query time against database size (1k, 10k, 50k frames),
// memory per frame, heap allocations per query, and recall@N on the real rtabmap_samples images.
// Single thread. The last line is one JSON object.
//
// Synthetic frames ("df" model, the figures of the JSON line): each vocabulary word w enters a
// frame with probability exp(-idf_w) = n_w / N, its document frequency in the training images,
// with weight idf_w; so posting lists grow as they would on images like the training set. A stress
// line ("random descriptors") pushes uniformly random 256-bit descriptors through the vocabulary
// instead: they fall into few words, every list grows with every frame, and the query cost is
// close to its worst case (entries * frames).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "allocation_guard.hpp"
#include "lcv/core/opencv_runtime.hpp"
#include "lcv/core/random.hpp"
#include "lcv/place_recognition/database.hpp"
#include "lcv/place_recognition/vocabulary_file.hpp"
#include "rtabmap_recall.hpp"
#include "synthetic_words.hpp"
#include "test_data.hpp"

namespace {

constexpr std::uint32_t kFeaturesPerFrame = 500;
constexpr std::uint32_t kQueries = 300;
constexpr std::uint32_t kStressQueries = 30;
/// Stop-word rule of the measured configuration (QueryOptions::stop_word_fraction).
double kStopWordFraction = 0.1;
constexpr std::uint32_t kResults = 50;

struct SweepPoint {
  std::uint32_t frames = 0;
  double p50_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
  double bytes_per_frame = 0.0;       // allocated bound: memory_bytes / max_frames
  double used_bytes_per_frame = 0.0;  // postings actually held
  double mean_entries = 0.0;
  std::uint64_t allocations = 0;
};

double percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  const auto index = static_cast<std::size_t>(p * static_cast<double>(values.size() - 1) + 0.5);
  return values[index];
}

enum class FrameModel { kDocumentFrequency, kRandomDescriptors };

bool sweep(const lcv::Vocabulary& vocabulary, std::uint32_t frames, FrameModel model,
           std::uint32_t queries, double stop_word_fraction, SweepPoint* point) {
  lcv::Pcg32 rng(frames, 99);
  lcv::Database database;
  lcv::DatabaseOptions options;
  options.max_frames = frames;
  options.max_entries_per_frame = kFeaturesPerFrame;
  lcv::Status status = database.init(options, vocabulary.word_count());
  if (!status.ok()) {
    std::fprintf(stderr, "error: %s\n", status.message());
    return false;
  }
  lcv::BowVector bow;
  if (!bow.init(kFeaturesPerFrame).ok()) {
    return false;
  }
  std::vector<lcv::Descriptor256> descriptors(kFeaturesPerFrame);
  std::vector<lcv::BowEntry> entries_buffer(kFeaturesPerFrame);
  std::vector<double> word_probability(vocabulary.word_count());
  for (std::uint32_t w = 0; w < vocabulary.word_count(); ++w) {
    word_probability[w] = std::exp(-static_cast<double>(vocabulary.idf()[w]));
  }
  auto make_frame = [&]() {
    if (model == FrameModel::kRandomDescriptors) {
      for (auto& d : descriptors) {
        d = lcv::test::random_descriptor(rng);
      }
      return vocabulary.transform(descriptors.data(), kFeaturesPerFrame, &bow);
    }
    std::uint32_t count = 0;
    for (std::uint32_t w = 0; w < vocabulary.word_count() && count < kFeaturesPerFrame; ++w) {
      if (vocabulary.idf()[w] > 0.0F && rng.bernoulli(word_probability[w])) {
        entries_buffer[count] = lcv::BowEntry{w, vocabulary.idf()[w]};
        ++count;
      }
    }
    return bow.assign_entries(entries_buffer.data(), count);
  };
  std::uint64_t entries = 0;
  for (std::uint32_t f = 0; f < frames; ++f) {
    status = make_frame();
    if (status.ok()) {
      status = database.add(f, bow);
    }
    if (!status.ok()) {
      std::fprintf(stderr, "error: %s\n", status.message());
      return false;
    }
    entries += bow.size();
  }
  std::vector<double> times;
  lcv::QueryResult results[kResults];
  lcv::QueryOptions query;
  query.max_results = kResults;
  query.exclude_recent_frames = 10;
  query.stop_word_fraction = stop_word_fraction;
  std::uint64_t allocations = 0;
  for (std::uint32_t q = 0; q < queries; ++q) {
    if (!make_frame().ok()) {
      return false;
    }
    std::uint32_t count = 0;
    lcv::test::AllocationGuard guard;
    const auto start = std::chrono::steady_clock::now();
    status = database.query(bow, query, results, kResults, &count);
    const auto stop = std::chrono::steady_clock::now();
    allocations += guard.allocations();
    if (!status.ok()) {
      std::fprintf(stderr, "error: %s\n", status.message());
      return false;
    }
    times.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
  }
  point->frames = frames;
  point->p50_us = percentile(times, 0.50);
  point->p99_us = percentile(times, 0.99);
  point->max_us = *std::max_element(times.begin(), times.end());
  point->bytes_per_frame = static_cast<double>(database.memory_bytes()) / frames;
  point->mean_entries = static_cast<double>(entries) / frames;
  // Per entry: a posting (8 bytes in a 31-posting block of 256) and its word in the word ring.
  point->used_bytes_per_frame = (256.0 / 31.0 + 4.0) * point->mean_entries + 32.0;
  point->allocations = allocations;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) {
    kStopWordFraction = std::atof(argv[1]);
  }
  lcv::use_single_threaded_opencv();
  lcv::Vocabulary vocabulary;
  const lcv::Status loaded = lcv::load_vocabulary(LCV_OPENCV_VOCABULARY, &vocabulary);
  if (!loaded.ok()) {
    std::fprintf(stderr, "error: %s\n", loaded.message());
    return 1;
  }
  std::printf("vocabulary %s: k %u, L %u, %u words, %zu bytes in memory\n", LCV_OPENCV_VOCABULARY,
              vocabulary.branching(), vocabulary.depth(), vocabulary.word_count(),
              vocabulary.memory_bytes());
  std::printf("%8s %10s %10s %10s %12s %12s %10s %8s\n", "frames", "p50_us", "p99_us", "max_us",
              "bytes/frame", "used_b/frame", "entries", "allocs");
  SweepPoint points[3];
  const std::uint32_t sizes[3] = {1000, 10000, 50000};
  std::uint64_t allocations = 0;
  std::uint64_t queries_run = 0;
  auto print = [](const char* model, const SweepPoint& p) {
    std::printf("%8u %10.1f %10.1f %10.1f %12.0f %12.0f %10.1f %8llu  %s\n", p.frames, p.p50_us,
                p.p99_us, p.max_us, p.bytes_per_frame, p.used_bytes_per_frame, p.mean_entries,
                static_cast<unsigned long long>(p.allocations), model);
  };
  for (int i = 0; i < 3; ++i) {
    if (!sweep(vocabulary, sizes[i], FrameModel::kDocumentFrequency, kQueries, kStopWordFraction,
               &points[i])) {
      return 1;
    }
    print("df model", points[i]);
    allocations += points[i].allocations;
    queries_run += kQueries;
  }
  SweepPoint stress;
  if (!sweep(vocabulary, 10000, FrameModel::kRandomDescriptors, kStressQueries, 1.0, &stress)) {
    return 1;
  }
  print("random descriptors (stress)", stress);
  allocations += stress.allocations;
  queries_run += kStressQueries;
  lcv::test::RecallFigures recall;
  const std::string folder = lcv::test::data_path("images/rtabmap_samples/");
  bool have_recall = false;
  if (lcv::test::data_file_available(folder + "loops_groundtruth.csv")) {
    const lcv::Status status =
        lcv::test::rtabmap_recall(folder, vocabulary, &recall, kStopWordFraction);
    if (!status.ok()) {
      std::fprintf(stderr, "error: %s\n", status.message());
      return 1;
    }
    have_recall = true;
    std::printf("rtabmap_samples: %u loop queries, recall@1 %.3f @5 %.3f @10 %.3f @50 %.3f\n",
                recall.queries, recall.recall_at_1, recall.recall_at_5, recall.recall_at_10,
                recall.recall_at_50);
  } else {
    std::printf("rtabmap_samples not found in %s: recall not measured\n", folder.c_str());
  }
  std::printf(
      "{\"query_us_p99_1k\": %.1f, \"query_us_p99_10k\": %.1f, \"query_us_p99_50k\": %.1f, "
      "\"query_us_p50_10k\": %.1f, \"bytes_per_frame\": %.0f, \"bytes_per_frame_used\": %.0f, "
      "\"recall_at_1\": %s, \"recall_at_5\": %s, \"recall_at_10\": %s, \"recall_at_50\": %s, "
      "\"allocations_per_query\": %.3f, \"stop_word_fraction\": %.3f, \"query_us_p99_10k_stress\": "
      "%.1f, \"vocabulary_words\": "
      "%u}\n",
      points[0].p99_us, points[1].p99_us, points[2].p99_us, points[1].p50_us,
      points[1].bytes_per_frame, points[1].used_bytes_per_frame,
      have_recall ? std::to_string(recall.recall_at_1).c_str() : "null",
      have_recall ? std::to_string(recall.recall_at_5).c_str() : "null",
      have_recall ? std::to_string(recall.recall_at_10).c_str() : "null",
      have_recall ? std::to_string(recall.recall_at_50).c_str() : "null",
      static_cast<double>(allocations + recall.allocations) /
          static_cast<double>(queries_run +
                              (have_recall ? std::uint64_t{lcv::test::kRtabmapImages} : 0U)),
      kStopWordFraction, stress.p99_us, vocabulary.word_count());
  return 0;
}
