// Vocabulary: a hierarchical vocabulary tree over 256-bit binary descriptors with idf weights
// (D. Nister and H. Stewenius, "Scalable Recognition with a Vocabulary Tree", CVPR 2006, section 3;
// for binary descriptors, k-majority instead of k-means as in D. Galvez-Lopez and J. D. Tardos,
// "Bags of Binary Words for Fast Place Recognition in Image Sequences", IEEE T-RO 2012, section
// III; the DBoW2 library).
//
// Training (train(), offline: the tool lcv_train_vocabulary)
//   The descriptors are clustered into at most `branching` (k) groups, each group again, down to
//   `depth` (L) levels: at most k^L leaves, the words. Clustering of one node's descriptors:
//   - fewer than k + 1 descriptors: each becomes a child of its own (DBoW2's rule);
//   - otherwise k-majority: k-means++ seeding with squared Hamming distances (D. Arthur and
//     S. Vassilvitskii, SODA 2007) drawn from one Pcg32, then at most max_iterations rounds of
//     "assign every descriptor to the nearest centre (ties: the lower centre index), set every
//     centre to the bitwise majority of its members (bit set iff more than half the members set
//     it)", stopping early when no assignment changes. Empty clusters are dropped.
//   Nodes are numbered breadth first (the root is node 0, children of a node are consecutive and
//   numbered after it), words in node order. idf_w = ln(N / n_w), N training images, n_w the images
//   in which word w occurs (n_w = 0 counts as 1). Same descriptors, options and seed: bit-identical
//   vocabulary on every platform (integer arithmetic, one seeded generator, fixed orders).
//
// Contract
// - train() allocates (work arrays of O(descriptors + nodes), then the tree); it is init-time only.
//   Its cost is O(descriptors * k * L * max_iterations) Hamming distances plus a 256-counter
//   majority per descriptor and iteration.
// - The tree: per node a centroid (32 bytes) and three 32-bit fields; per word one float idf.
//   memory_bytes() gives the total (10^4 words: about 0.5 MB).
// - word_of() descends the tree: at most k * L Hamming distances, no allocation.
//   transform() maps an image's descriptors to its BowVector: count * k * L distances plus a sort
//   of `count` words, no allocation.
// - A default-constructed Vocabulary is empty; word_of/transform on it are preconditions violated
//   (transform reports kFailedPrecondition).
// - Files: vocabulary_file.hpp (save / load, versioned, checksummed).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "lcv/core/status.hpp"
#include "lcv/features/descriptor.hpp"
#include "lcv/place_recognition/bow_vector.hpp"

namespace lcv {

struct VocabularyOptions {
  /// k: children per node (>= 2).
  std::uint32_t branching = 10;
  /// L: levels below the root (>= 1). k^L is the most words; k^L <= kMaxWords.
  std::uint32_t depth = 4;
  /// k-majority rounds per node at most.
  std::uint32_t max_iterations = 10;
  /// Seed of the Pcg32 that draws the k-means++ centres.
  std::uint64_t seed = 1;
};

/// The training set: all descriptors, image after image. Image i holds the descriptors
/// [image_offsets[i], image_offsets[i + 1]); image_offsets has image_count + 1 entries, the last
/// equal to descriptor_count. The images only matter for the idf weights.
struct VocabularyTrainingData {
  const Descriptor256* descriptors = nullptr;
  std::size_t descriptor_count = 0;
  const std::size_t* image_offsets = nullptr;
  std::uint32_t image_count = 0;
};

struct VocabularyTrainingSummary {
  std::uint32_t node_count = 0;
  std::uint32_t word_count = 0;
  /// Nodes clustered by k-majority (more than k descriptors) and the rounds they took in total.
  std::uint32_t clustered_nodes = 0;
  std::uint64_t iterations = 0;
};

/// Called during training with the work done so far and the total (arbitrary units, done <= total).
using VocabularyTrainingProgress = void (*)(void* user, std::uint64_t done, std::uint64_t total);

class Vocabulary {
 public:
  /// Most words a vocabulary may have (2^24: 16.7 million; the DBoW2 ORB vocabulary has 10^6).
  static constexpr std::uint64_t kMaxWords = std::uint64_t{1} << 24U;
  /// Node without a word (an inner node).
  static constexpr std::uint32_t kNoWord = 0xFFFFFFFFU;

  Vocabulary() noexcept = default;
  Vocabulary(const Vocabulary&) = delete;
  Vocabulary& operator=(const Vocabulary&) = delete;
  Vocabulary(Vocabulary&&) noexcept = default;
  Vocabulary& operator=(Vocabulary&&) noexcept = default;
  ~Vocabulary() = default;

  /// Trains the tree and the idf weights (see the header comment). Replaces any previous content.
  [[nodiscard]] Status train(const VocabularyTrainingData& data, const VocabularyOptions& options,
                             VocabularyTrainingProgress progress = nullptr, void* user = nullptr,
                             VocabularyTrainingSummary* summary = nullptr);

  /// Allocates storage for a tree of `node_count` nodes and `word_count` words with the given
  /// shape, all fields zero (the file reader fills it through the mutable accessors). Validates the
  /// sizes only; validate_structure() checks the filled tree.
  [[nodiscard]] Status allocate(std::uint32_t branching, std::uint32_t depth,
                                std::uint32_t node_count, std::uint32_t word_count);
  /// Checks that the tree is well formed: children after their parent and inside the array, at
  /// most `branching` per node, at most `depth` levels, every leaf with a distinct word and every
  /// word at a leaf, idf finite and >= 0. O(nodes + words).
  [[nodiscard]] Status validate_structure() const noexcept;

  [[nodiscard]] bool empty() const noexcept { return node_count_ == 0; }
  [[nodiscard]] std::uint32_t branching() const noexcept { return branching_; }
  [[nodiscard]] std::uint32_t depth() const noexcept { return depth_; }
  [[nodiscard]] std::uint32_t node_count() const noexcept { return node_count_; }
  [[nodiscard]] std::uint32_t word_count() const noexcept { return word_count_; }
  [[nodiscard]] std::size_t memory_bytes() const noexcept;

  /// The leaf word of `descriptor`. Precondition: !empty().
  [[nodiscard]] WordId word_of(const Descriptor256& descriptor) const noexcept;
  /// The BowVector of an image's descriptors. count <= bow->capacity().
  [[nodiscard]] Status transform(const Descriptor256* descriptors, std::uint32_t count,
                                 BowVector* bow) const noexcept;

  // Tree arrays (node-indexed: centroid, first child, child count, word; word-indexed: idf).
  [[nodiscard]] const Descriptor256* centroids() const noexcept { return centroids_.get(); }
  [[nodiscard]] const std::uint32_t* first_children() const noexcept {
    return first_children_.get();
  }
  [[nodiscard]] const std::uint32_t* child_counts() const noexcept { return child_counts_.get(); }
  [[nodiscard]] const std::uint32_t* node_words() const noexcept { return node_words_.get(); }
  [[nodiscard]] const float* idf() const noexcept { return idf_.get(); }
  [[nodiscard]] Descriptor256* mutable_centroids() noexcept { return centroids_.get(); }
  [[nodiscard]] std::uint32_t* mutable_first_children() noexcept { return first_children_.get(); }
  [[nodiscard]] std::uint32_t* mutable_child_counts() noexcept { return child_counts_.get(); }
  [[nodiscard]] std::uint32_t* mutable_node_words() noexcept { return node_words_.get(); }
  [[nodiscard]] float* mutable_idf() noexcept { return idf_.get(); }

 private:
  std::unique_ptr<Descriptor256[]> centroids_;
  std::unique_ptr<std::uint32_t[]> first_children_;
  std::unique_ptr<std::uint32_t[]> child_counts_;
  std::unique_ptr<std::uint32_t[]> node_words_;
  std::unique_ptr<float[]> idf_;
  std::uint32_t branching_ = 0;
  std::uint32_t depth_ = 0;
  std::uint32_t node_count_ = 0;
  std::uint32_t word_count_ = 0;
};

}  // namespace lcv
