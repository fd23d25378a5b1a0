// Vocabulary training (determinism, shape, idf) and the file format: round trip, truncation,
// corruption, wrong magic/version, and loading into preallocated storage.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "allocation_guard.hpp"
#include "lcv/place_recognition/vocabulary.hpp"
#include "lcv/place_recognition/vocabulary_file.hpp"
#include "synthetic_words.hpp"

namespace lcv {
namespace {

VocabularyTrainingData training_data(const test::SyntheticImages& images) {
  return VocabularyTrainingData{images.descriptors.data(), images.descriptors.size(),
                                images.offsets.data(), images.images};
}

std::vector<std::uint8_t> serialize(const Vocabulary& vocabulary) {
  std::vector<std::uint8_t> bytes(vocabulary_file_bytes(vocabulary));
  EXPECT_TRUE(serialize_vocabulary(vocabulary, bytes.data(), bytes.size()).ok());
  return bytes;
}

class VocabularyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    images_ = test::make_synthetic_images(40, 10, 60, 6, 11);
    options_.branching = 6;
    options_.depth = 3;
    options_.seed = 5;
    ASSERT_TRUE(
        vocabulary_.train(training_data(images_), options_, nullptr, nullptr, &summary_).ok());
  }
  test::SyntheticImages images_;
  VocabularyOptions options_;
  Vocabulary vocabulary_;
  VocabularyTrainingSummary summary_;
};

TEST(Crc32, MatchesTheStandardCheckValue) {
  const char* text = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(text), 9), 0xCBF43926U);
}

TEST_F(VocabularyTest, TreeHasTheConfiguredShape) {
  EXPECT_EQ(vocabulary_.branching(), 6U);
  EXPECT_EQ(vocabulary_.depth(), 3U);
  EXPECT_EQ(summary_.word_count, vocabulary_.word_count());
  EXPECT_LE(vocabulary_.word_count(), 6U * 6U * 6U);
  // 600 distinct prototypes: a full tree of 216 leaves is expected.
  EXPECT_GT(vocabulary_.word_count(), 150U);
  EXPECT_GT(summary_.clustered_nodes, 1U);
  EXPECT_TRUE(vocabulary_.validate_structure().ok());
  for (std::uint32_t w = 0; w < vocabulary_.word_count(); ++w) {
    EXPECT_GE(vocabulary_.idf()[w], 0.0F);
    EXPECT_LE(vocabulary_.idf()[w], std::log(40.0F) + 1e-5F);
  }
}

TEST_F(VocabularyTest, TrainingIsDeterministicGivenTheSeed) {
  Vocabulary again;
  ASSERT_TRUE(again.train(training_data(images_), options_).ok());
  EXPECT_EQ(serialize(vocabulary_), serialize(again));
  VocabularyOptions other = options_;
  other.seed = 6;
  Vocabulary different;
  ASSERT_TRUE(different.train(training_data(images_), other).ok());
  EXPECT_NE(serialize(vocabulary_), serialize(different));
}

TEST_F(VocabularyTest, TransformIsNormalisedSortedAndAllocationFree) {
  BowVector bow;
  ASSERT_TRUE(bow.init(images_.per_image).ok());
  test::AllocationGuard guard;
  ASSERT_TRUE(vocabulary_.transform(images_.image(3), images_.per_image, &bow).ok());
  EXPECT_EQ(guard.allocations(), 0U);
  ASSERT_GT(bow.size(), 0U);
  double total = 0.0;
  for (std::uint32_t e = 0; e < bow.size(); ++e) {
    EXPECT_GT(bow[e].weight, 0.0F);
    if (e > 0) {
      EXPECT_LT(bow[e - 1].word, bow[e].word);
    }
    total += static_cast<double>(bow[e].weight);
  }
  EXPECT_NEAR(total, 1.0, 1e-5);
  EXPECT_NEAR(l1_score(bow, bow), 1.0F, 1e-5F);
  // Same place (3 and 13) scores higher than another place (3 and 4).
  BowVector same;
  BowVector other;
  ASSERT_TRUE(same.init(images_.per_image).ok());
  ASSERT_TRUE(other.init(images_.per_image).ok());
  ASSERT_TRUE(vocabulary_.transform(images_.image(13), images_.per_image, &same).ok());
  ASSERT_TRUE(vocabulary_.transform(images_.image(4), images_.per_image, &other).ok());
  EXPECT_GT(l1_score(bow, same), l1_score(bow, other) + 0.2F);
}

TEST_F(VocabularyTest, RejectsBadOptions) {
  Vocabulary v;
  VocabularyOptions bad = options_;
  bad.branching = 1;
  EXPECT_EQ(v.train(training_data(images_), bad).code(), StatusCode::kInvalidArgument);
  bad = options_;
  bad.branching = 1000;
  bad.depth = 4;
  EXPECT_EQ(v.train(training_data(images_), bad).code(), StatusCode::kInvalidArgument);
  BowVector bow;
  ASSERT_TRUE(bow.init(4).ok());
  EXPECT_EQ(v.transform(images_.image(0), 4, &bow).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(vocabulary_.transform(images_.image(0), 5, &bow).code(), StatusCode::kCapacityExceeded);
}

TEST_F(VocabularyTest, FileRoundTrip) {
  const std::string path = ::testing::TempDir() + "lcv_test_vocabulary.lcvvoc";
  ASSERT_TRUE(save_vocabulary(vocabulary_, path.c_str()).ok());
  Vocabulary loaded;
  const Status status = load_vocabulary(path.c_str(), &loaded);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(serialize(loaded), serialize(vocabulary_));
  for (std::uint32_t i = 0; i < 200; ++i) {
    EXPECT_EQ(loaded.word_of(images_.descriptors[i]), vocabulary_.word_of(images_.descriptors[i]));
  }
  // Loading again into the same (preallocated) vocabulary reuses its storage.
  const Descriptor256* storage = loaded.centroids();
  ASSERT_TRUE(load_vocabulary(path.c_str(), &loaded).ok());
  EXPECT_EQ(loaded.centroids(), storage);
  std::remove(path.c_str());
}

TEST_F(VocabularyTest, MissingFileIsNotFound) {
  Vocabulary loaded;
  const Status status = load_vocabulary("/nonexistent/folder/v.lcvvoc", &loaded);
  EXPECT_EQ(status.code(), StatusCode::kNotFound);
  EXPECT_NE(std::string(status.message()).find("/nonexistent/folder/v.lcvvoc"), std::string::npos);
}

TEST_F(VocabularyTest, TruncatedFilesAreRejected) {
  const std::vector<std::uint8_t> bytes = serialize(vocabulary_);
  for (const std::size_t size :
       {std::size_t{0}, std::size_t{10}, kVocabularyHeaderBytes - 1, kVocabularyHeaderBytes,
        kVocabularyHeaderBytes + 100, bytes.size() - 1}) {
    Vocabulary loaded;
    const Status status = parse_vocabulary(bytes.data(), size, "v.lcvvoc", &loaded);
    EXPECT_EQ(status.code(), StatusCode::kParseError) << size;
    EXPECT_NE(std::string(status.message()).find("truncated"), std::string::npos)
        << status.message();
    EXPECT_NE(std::string(status.message()).find("v.lcvvoc"), std::string::npos);
  }
}

TEST_F(VocabularyTest, CorruptFilesAreRejected) {
  const std::vector<std::uint8_t> bytes = serialize(vocabulary_);
  // Every 97th byte of the payload, one bit flipped: the checksum catches it.
  for (std::size_t offset = kVocabularyHeaderBytes; offset < bytes.size(); offset += 97) {
    std::vector<std::uint8_t> corrupt = bytes;
    corrupt[offset] ^= 0x10U;
    Vocabulary loaded;
    const Status status = parse_vocabulary(corrupt.data(), corrupt.size(), "v.lcvvoc", &loaded);
    ASSERT_EQ(status.code(), StatusCode::kParseError) << offset;
    EXPECT_NE(std::string(status.message()).find("corrupt"), std::string::npos) << status.message();
  }
  // Header fields: branching (offset 16) and the node count (offset 24).
  for (const std::size_t offset : {std::size_t{16}, std::size_t{24}, std::size_t{40}}) {
    std::vector<std::uint8_t> corrupt = bytes;
    corrupt[offset] ^= 0x01U;
    Vocabulary loaded;
    const Status status = parse_vocabulary(corrupt.data(), corrupt.size(), "v.lcvvoc", &loaded);
    EXPECT_EQ(status.code(), StatusCode::kParseError) << offset;
  }
  std::vector<std::uint8_t> wrong_magic = bytes;
  wrong_magic[0] = 'X';
  Vocabulary loaded;
  Status status = parse_vocabulary(wrong_magic.data(), wrong_magic.size(), "v.lcvvoc", &loaded);
  EXPECT_NE(std::string(status.message()).find("magic"), std::string::npos) << status.message();
  std::vector<std::uint8_t> wrong_version = bytes;
  wrong_version[8] = 9;
  status = parse_vocabulary(wrong_version.data(), wrong_version.size(), "v.lcvvoc", &loaded);
  EXPECT_NE(std::string(status.message()).find("version 9"), std::string::npos) << status.message();
  std::vector<std::uint8_t> longer = bytes;
  longer.push_back(0);
  status = parse_vocabulary(longer.data(), longer.size(), "v.lcvvoc", &loaded);
  EXPECT_NE(std::string(status.message()).find("overlong"), std::string::npos) << status.message();
}

TEST_F(VocabularyTest, StructurallyInvalidTreeIsRejectedEvenWithAValidChecksum) {
  std::vector<std::uint8_t> bytes = serialize(vocabulary_);
  // Root's first child (payload offset 32) pointing at itself, then re-checksummed.
  bytes[kVocabularyHeaderBytes + 32] = 0;
  const std::uint32_t payload_crc =
      crc32(bytes.data() + kVocabularyHeaderBytes, bytes.size() - kVocabularyHeaderBytes);
  for (std::uint32_t i = 0; i < 4; ++i) {
    bytes[40 + i] = static_cast<std::uint8_t>(payload_crc >> (8U * i));
  }
  const std::uint32_t header_crc = crc32(bytes.data(), 44);
  for (std::uint32_t i = 0; i < 4; ++i) {
    bytes[44 + i] = static_cast<std::uint8_t>(header_crc >> (8U * i));
  }
  Vocabulary loaded;
  const Status status = parse_vocabulary(bytes.data(), bytes.size(), "v.lcvvoc", &loaded);
  EXPECT_EQ(status.code(), StatusCode::kParseError);
  EXPECT_NE(std::string(status.message()).find("breadth-first"), std::string::npos)
      << status.message();
}

}  // namespace
}  // namespace lcv
