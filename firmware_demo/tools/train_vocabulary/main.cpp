// lcv_train_vocabulary: trains the place-recognition vocabulary from images.
//
//   lcv_train_vocabulary --output vocabulary.lcvvoc [--branching 10] [--depth 4]
//                        [--iterations 10] [--seed 1] [--features 500]
//                        [--extractor opencv|own] [--list images.txt] [--golden FILE]
//                        [FOLDER ...]
//
// Every *.pgm file of each FOLDER (not recursive, sorted by name) and every line of the list file
// (a PGM path; relative paths are relative to the list file's folder; '#' starts a comment) is an
// image. ORB features (lcv::OrbExtractor, the pipeline's settings; --extractor own: lcv's own
// FastOrbExtractor, for a vocabulary of the descriptors of `features.extractor: own`, images up to
// 752x480) are extracted from each, the
// vocabulary tree is trained on all descriptors and written. Progress goes to stderr; the summary
// to stdout. The same images, options and seed give a byte-identical file. The output's folder is
// checked for writability first; the file is written atomically (port's write_file_atomically):
// a failed write keeps an existing file. The summary ends with the file's FNV-1a 64 digest
// (lcv::fnv1a_64, the identity checkpoints record). --golden FILE compares the digest, node and
// word counts with a golden file ("digest 0x...", "nodes N", "words N" lines; with the environment
// variable LCV_WRITE_GOLDEN set it writes that file instead): the cross-target test of ctest
// lcv_train_vocabulary_golden. Exit codes: 0 written (and equal to the golden), 1 error (the
// reason printed), 2 usage, 3 the digest differs from the golden file.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lcv/capture/pgm.hpp"
#include "lcv/core/record_file.hpp"
#include "lcv/features/orb_extractor.hpp"
#include "lcv/place_recognition/vocabulary.hpp"
#include "lcv/place_recognition/vocabulary_file.hpp"
#include "lcv/port/durable_file.hpp"

namespace {

void usage() {
  std::fprintf(
      stderr,
      "usage: lcv_train_vocabulary --output FILE [--branching K] [--depth L]\n"
      "                            [--iterations N] [--seed S] [--features F]\n"
      "                            [--extractor opencv|own] [--list FILE] [--golden FILE]\n"
      "                            [FOLDER ...]\n"
      "  Trains a vocabulary tree (k-majority, idf) on the ORB features of the PGM\n"
      "  images of the folders and/or the list file and writes it to FILE.\n");
}

bool parse_unsigned(const char* text, unsigned long long max, unsigned long long* value) {
  errno = 0;
  char* end = nullptr;
  const unsigned long long parsed = std::strtoull(text, &end, 10);
  if (errno != 0 || end == text || *end != '\0' || parsed > max || text[0] == '-') {
    return false;
  }
  *value = parsed;
  return true;
}

bool add_folder(const std::string& folder, std::vector<std::string>* paths) {
  std::error_code error;
  std::vector<std::string> found;
  for (std::filesystem::directory_iterator it(folder, error), end; !error && it != end;
       it.increment(error)) {
    if (it->is_regular_file(error) && it->path().extension() == ".pgm") {
      found.push_back(it->path().string());
    }
  }
  if (error) {
    std::fprintf(stderr, "error: %s: cannot list the folder: %s\n", folder.c_str(),
                 error.message().c_str());
    return false;
  }
  if (found.empty()) {
    std::fprintf(stderr, "error: %s: no .pgm files in this folder\n", folder.c_str());
    return false;
  }
  std::sort(found.begin(), found.end());
  paths->insert(paths->end(), found.begin(), found.end());
  return true;
}

bool add_list(const std::string& list, std::vector<std::string>* paths) {
  std::ifstream file(list);
  if (!file) {
    std::fprintf(stderr, "error: %s: cannot open the list file\n", list.c_str());
    return false;
  }
  const std::filesystem::path base = std::filesystem::path(list).parent_path();
  std::string line;
  int line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) {
      line.erase(hash);
    }
    line.erase(0, line.find_first_not_of(" \t\r"));
    line.erase(line.find_last_not_of(" \t\r") + 1);
    if (line.empty()) {
      continue;
    }
    const std::filesystem::path path(line);
    paths->push_back(path.is_absolute() ? path.string() : (base / path).string());
  }
  if (paths->empty()) {
    std::fprintf(stderr, "error: %s: no image paths in the list file\n", list.c_str());
    return false;
  }
  return true;
}

struct ProgressState {
  int last_percent = -1;
};

void report_progress(void* user, std::uint64_t done, std::uint64_t total) {
  auto* state = static_cast<ProgressState*>(user);
  const int percent = total == 0 ? 100 : static_cast<int>(100 * done / total);
  if (percent / 5 != state->last_percent / 5) {
    state->last_percent = percent;
    std::fprintf(stderr, "\rtraining: %3d %%", percent);
    if (percent >= 100) {
      std::fprintf(stderr, "\n");
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string output;
  std::vector<std::string> folders;
  std::string list;
  std::string golden;
  lcv::VocabularyOptions options;
  lcv::OrbOptions orb;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    unsigned long long value = 0;
    auto number = [&](unsigned long long max) {
      if (!has_value || !parse_unsigned(argv[i + 1], max, &value)) {
        std::fprintf(stderr, "error: %s needs a whole number <= %llu\n", arg.c_str(), max);
        std::exit(2);
      }
      ++i;
      return value;
    };
    if (arg == "--help" || arg == "-h") {
      usage();
      return 0;
    } else if (arg == "--output" && has_value) {
      output = argv[++i];
    } else if (arg == "--list" && has_value) {
      list = argv[++i];
    } else if (arg == "--golden" && has_value) {
      golden = argv[++i];
    } else if (arg == "--branching") {
      options.branching = static_cast<std::uint32_t>(number(1000));
    } else if (arg == "--depth") {
      options.depth = static_cast<std::uint32_t>(number(24));
    } else if (arg == "--iterations") {
      options.max_iterations = static_cast<std::uint32_t>(number(1000));
    } else if (arg == "--seed") {
      options.seed = number(~0ULL);
    } else if (arg == "--features") {
      orb.max_features = static_cast<std::uint32_t>(number(100000));
      orb.candidate_features = std::max(orb.candidate_features, 3 * orb.max_features);
    } else if (arg == "--extractor" && has_value) {
      const std::string name = argv[++i];
      if (name != "own" && name != "opencv") {
        std::fprintf(stderr, "error: --extractor must be own or opencv, not '%s'\n", name.c_str());
        return 2;
      }
      orb.implementation =
          name == "own" ? lcv::OrbImplementation::kOwn : lcv::OrbImplementation::kOpenCv;
    } else if (!arg.empty() && arg[0] == '-') {
      std::fprintf(stderr, "error: unknown option or missing value: %s\n", arg.c_str());
      usage();
      return 2;
    } else {
      folders.push_back(arg);
    }
  }
  if (output.empty() || (folders.empty() && list.empty())) {
    usage();
    return 2;
  }
  // The output's folder must be writable before the training, not after it.
  {
    const std::size_t slash = output.find_last_of('/');
    const std::string folder = slash == std::string::npos ? "." : output.substr(0, slash + 1);
    const lcv::Status writable = lcv::port::check_directory_writable(folder.c_str());
    if (!writable.ok()) {
      std::fprintf(stderr, "error: --output: %s\n", writable.message());
      return 1;
    }
  }
  std::vector<std::string> paths;
  for (const std::string& folder : folders) {
    if (!add_folder(folder, &paths)) {
      return 1;
    }
  }
  if (!list.empty() && !add_list(list, &paths)) {
    return 1;
  }

  const auto start = std::chrono::steady_clock::now();
  lcv::OrbExtractor extractor;
  lcv::Status status = extractor.init(orb);
  if (!status.ok()) {
    std::fprintf(stderr, "error: %s\n", status.message());
    return 1;
  }
  lcv::FeatureSet features;
  if (!features.init(orb.max_features).ok()) {
    std::fprintf(stderr, "error: out of memory\n");
    return 1;
  }
  std::vector<lcv::Descriptor256> descriptors;
  std::vector<std::size_t> offsets{0};
  cv::Mat image;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    status = lcv::read_pgm(paths[i].c_str(), &image);
    if (status.ok() && image.type() != CV_8UC1) {
      status =
          lcv::Status::error(lcv::StatusCode::kInvalidArgument,
                             "%s: 16-bit PGM, an 8-bit grey image is needed", paths[i].c_str());
    }
    if (status.ok()) {
      status = extractor.extract(image, &features);
      if (!status.ok()) {
        status = status.with_prefix(paths[i].c_str());
      }
    }
    if (!status.ok()) {
      std::fprintf(stderr, "\nerror: %s\n", status.message());
      return 1;
    }
    descriptors.insert(descriptors.end(), features.descriptors(),
                       features.descriptors() + features.count());
    offsets.push_back(descriptors.size());
    if ((i + 1) % 10 == 0 || i + 1 == paths.size()) {
      std::fprintf(stderr, "\rfeatures: image %zu / %zu, %zu descriptors", i + 1, paths.size(),
                   descriptors.size());
    }
  }
  std::fprintf(stderr, "\n");

  lcv::Vocabulary vocabulary;
  ProgressState progress;
  lcv::VocabularyTrainingSummary summary;
  status = vocabulary.train(
      lcv::VocabularyTrainingData{descriptors.data(), descriptors.size(), offsets.data(),
                                  static_cast<std::uint32_t>(paths.size())},
      options, report_progress, &progress, &summary);
  if (!status.ok()) {
    std::fprintf(stderr, "\nerror: %s\n", status.message());
    return 1;
  }
  // The file image in memory, then temporary file, fsync, rename, folder fsync: a failed write
  // (full disk, file size limit) leaves an existing vocabulary at `output` as it was.
  std::vector<std::uint8_t> file_image(lcv::vocabulary_file_bytes(vocabulary));
  status = lcv::serialize_vocabulary(vocabulary, file_image.data(), file_image.size());
  if (status.ok()) {
    status = lcv::port::write_file_atomically(output.c_str(), file_image.data(), file_image.size());
  }
  if (!status.ok()) {
    std::fprintf(stderr, "error: %s\n", status.message());
    return 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "vocabulary %s: %zu images, %zu descriptors, branching %u, depth %u, seed %llu: "
      "%u nodes, %u words, %zu bytes, %.1f s (%llu k-majority rounds on %u nodes)\n",
      output.c_str(), paths.size(), descriptors.size(), options.branching, options.depth,
      static_cast<unsigned long long>(options.seed), summary.node_count, summary.word_count,
      lcv::vocabulary_file_bytes(vocabulary), seconds,
      static_cast<unsigned long long>(summary.iterations), summary.clustered_nodes);
  const std::uint64_t digest = lcv::fnv1a_64(file_image.data(), file_image.size());
  char expected_text[128];
  std::snprintf(expected_text, sizeof(expected_text), "digest 0x%016llx\nnodes %u\nwords %u\n",
                static_cast<unsigned long long>(digest), summary.node_count, summary.word_count);
  std::printf("%s", expected_text);
  if (golden.empty()) {
    return 0;
  }
  if (std::getenv("LCV_WRITE_GOLDEN") != nullptr) {
    const std::string content =
        std::string(
            "# lcv_train_vocabulary --golden: the vocabulary file's FNV-1a 64 digest and\n"
            "# its size, the same on every target (firmware_demo/tools/train_vocabulary).\n") +
        expected_text;
    const lcv::Status written =
        lcv::port::write_file_atomically(golden.c_str(), content.data(), content.size());
    if (!written.ok()) {
      std::fprintf(stderr, "error: --golden: %s\n", written.message());
      return 1;
    }
    std::printf("wrote %s\n", golden.c_str());
    return 0;
  }
  std::ifstream file(golden);
  if (!file) {
    std::fprintf(stderr, "error: --golden: cannot read %s\n", golden.c_str());
    return 1;
  }
  std::string expected;
  std::string line;
  while (std::getline(file, line)) {
    if (!line.empty() && line[0] != '#') {
      expected += line + "\n";
    }
  }
  if (expected != expected_text) {
    std::fprintf(stderr, "error: %s expects\n%sthis run gave\n%s", golden.c_str(), expected.c_str(),
                 expected_text);
    return 3;
  }
  std::printf("equal to %s\n", golden.c_str());
  return 0;
}
