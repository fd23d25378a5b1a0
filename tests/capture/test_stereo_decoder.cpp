#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "allocation_guard.hpp"
#include "lcv/capture/stereo_decoder.hpp"

namespace lcv {
namespace {

constexpr std::array<BayerPattern, 4> kPatterns = {BayerPattern::kRggb, BayerPattern::kGrbg,
                                                   BayerPattern::kGbrg, BayerPattern::kBggr};

// ---------------------------------------------------------------------------------------------
// Independent reference: colours from the pattern's name, nearest same-colour samples searched
// in the 3x3 neighbourhood with reflect-101 indices, luma from the BT.601 weights.

struct Rgb {
  int red;
  int green;
  int blue;
};

// 0 = red, 1 = green, 2 = blue at (row, column), read from the name ("rggb": row-major 2x2 cell).
int colour_at(BayerPattern pattern, int row, int column) {
  const char letter = bayer_pattern_name(pattern)[(row % 2) * 2 + column % 2];
  return letter == 'r' ? 0 : (letter == 'g' ? 1 : 2);
}

int mirror(int index, int size) {
  if (index < 0) {
    return -index;
  }
  if (index >= size) {
    return 2 * size - 2 - index;
  }
  return index;
}

int channel(const Rgb& rgb, int colour) {
  return colour == 0 ? rgb.red : (colour == 1 ? rgb.green : rgb.blue);
}

int luma(const Rgb& rgb) {
  return (77 * rgb.red + 150 * rgb.green + 29 * rgb.blue + 128) >> 8;
}

// Mosaic of an RGB image: each pixel keeps the channel the pattern samples there.
cv::Mat mosaic(const std::vector<Rgb>& image, int width, int height, BayerPattern pattern) {
  cv::Mat result(height, width, CV_8UC1);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      result.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(
          channel(image[static_cast<std::size_t>(r * width + c)], colour_at(pattern, r, c)));
    }
  }
  return result;
}

// Bilinear reference: the sample itself, else the mean (rounded half up) of the orthogonal
// neighbours of that colour, else of the diagonal ones.
Rgb reference_demosaic(const cv::Mat& raw, BayerPattern pattern, int row, int column) {
  int values[3] = {0, 0, 0};
  for (int colour = 0; colour < 3; ++colour) {
    if (colour_at(pattern, row, column) == colour) {
      values[colour] = raw.at<std::uint8_t>(row, column);
      continue;
    }
    const int orthogonal[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
    const int diagonal[4][2] = {{-1, -1}, {-1, 1}, {1, -1}, {1, 1}};
    for (const auto* offsets : {orthogonal, diagonal}) {
      int sum = 0;
      int count = 0;
      for (int k = 0; k < 4; ++k) {
        const int r = mirror(row + offsets[k][0], raw.rows);
        const int c = mirror(column + offsets[k][1], raw.cols);
        if (colour_at(pattern, r, c) == colour) {
          sum += raw.at<std::uint8_t>(r, c);
          ++count;
        }
      }
      if (count > 0) {
        values[colour] = (sum + count / 2) / count;
        break;
      }
    }
  }
  return {values[0], values[1], values[2]};
}

Rgb rgb_at(const cv::Mat& rgb, int row, int column) {
  const std::uint8_t* pixel = rgb.ptr<std::uint8_t>(row) + 3 * column;
  return {pixel[0], pixel[1], pixel[2]};
}

cv::Mat demosaic_rgb(const cv::Mat& raw, BayerPattern pattern) {
  cv::Mat rgb(raw.rows, raw.cols, CV_8UC3, cv::Scalar::all(0));
  demosaic_bilinear_rgb(raw.ptr<std::uint8_t>(0), raw.step[0], static_cast<std::uint32_t>(raw.cols),
                        static_cast<std::uint32_t>(raw.rows), pattern, rgb.ptr<std::uint8_t>(0),
                        rgb.step[0]);
  return rgb;
}

cv::Mat demosaic_grey(const cv::Mat& raw, BayerPattern pattern) {
  cv::Mat grey(raw.rows, raw.cols, CV_8UC1, cv::Scalar::all(0));
  demosaic_bilinear_grey(raw.ptr<std::uint8_t>(0), raw.step[0],
                         static_cast<std::uint32_t>(raw.cols), static_cast<std::uint32_t>(raw.rows),
                         pattern, grey.ptr<std::uint8_t>(0), grey.step[0]);
  return grey;
}

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

// ---------------------------------------------------------------------------------------------
// Frames built byte by byte.

struct FrameBuffer {
  std::vector<std::uint8_t> bytes;
  RawFrame frame;
};

// Interleaved frame whose byte 0 comes from `first` and byte 1 from `second`; `padding` bytes of
// 0xEE end every row.
FrameBuffer interleaved_frame(const cv::Mat& first, const cv::Mat& second, std::size_t padding) {
  FrameBuffer buffer;
  const auto width = static_cast<std::size_t>(first.cols);
  const std::size_t stride = 2 * width + padding;
  buffer.bytes.assign(stride * static_cast<std::size_t>(first.rows), 0xEE);
  for (int r = 0; r < first.rows; ++r) {
    for (std::size_t c = 0; c < width; ++c) {
      buffer.bytes[static_cast<std::size_t>(r) * stride + 2 * c] = first.ptr<std::uint8_t>(r)[c];
      buffer.bytes[static_cast<std::size_t>(r) * stride + 2 * c + 1] =
          second.ptr<std::uint8_t>(r)[c];
    }
  }
  buffer.frame.data = buffer.bytes.data();
  buffer.frame.bytes = buffer.bytes.size();
  buffer.frame.width = static_cast<std::uint32_t>(first.cols);
  buffer.frame.height = static_cast<std::uint32_t>(first.rows);
  buffer.frame.stride = stride;
  buffer.frame.format = PixelFormat::kStereoInterleaved16;
  return buffer;
}

FrameBuffer planar_frame(const cv::Mat& left, const cv::Mat& right, std::size_t padding) {
  FrameBuffer buffer;
  const auto width = static_cast<std::size_t>(left.cols);
  const auto height = static_cast<std::size_t>(left.rows);
  const std::size_t stride = width + padding;
  buffer.bytes.assign(stride * 2 * height, 0xEE);
  for (std::size_t r = 0; r < height; ++r) {
    std::memcpy(&buffer.bytes[r * stride], left.ptr<std::uint8_t>(static_cast<int>(r)), width);
    std::memcpy(&buffer.bytes[(height + r) * stride], right.ptr<std::uint8_t>(static_cast<int>(r)),
                width);
  }
  buffer.frame.data = buffer.bytes.data();
  buffer.frame.bytes = buffer.bytes.size();
  buffer.frame.width = static_cast<std::uint32_t>(width);
  buffer.frame.height = static_cast<std::uint32_t>(height);
  buffer.frame.stride = stride;
  buffer.frame.format = PixelFormat::kStereoPlanar8;
  return buffer;
}

cv::Mat pseudo_random_image(int width, int height, std::uint32_t seed) {
  cv::Mat image(height, width, CV_8UC1);
  std::uint32_t state = seed;
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      state = state * 1664525U + 1013904223U;  // Numerical Recipes LCG
      image.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(state >> 24);
    }
  }
  return image;
}

// ---------------------------------------------------------------------------------------------

TEST(StereoDecoderNames, ParseAndNameRoundTrip) {
  for (const BayerPattern pattern : {BayerPattern::kNone, BayerPattern::kRggb, BayerPattern::kGrbg,
                                     BayerPattern::kGbrg, BayerPattern::kBggr}) {
    BayerPattern parsed = BayerPattern::kNone;
    ASSERT_TRUE(parse_bayer_pattern(bayer_pattern_name(pattern), &parsed))
        << bayer_pattern_name(pattern);
    EXPECT_EQ(parsed, pattern);
  }
  EXPECT_STREQ(bayer_pattern_name(BayerPattern::kGbrg), "gbrg");
  EXPECT_STREQ(bayer_pattern_name(static_cast<BayerPattern>(42)), "unknown");
  BayerPattern pattern = BayerPattern::kRggb;
  EXPECT_FALSE(parse_bayer_pattern("RGGB", &pattern));
  EXPECT_FALSE(parse_bayer_pattern("rgb", &pattern));
  EXPECT_FALSE(parse_bayer_pattern("", &pattern));
  EXPECT_FALSE(parse_bayer_pattern(nullptr, &pattern));
  EXPECT_FALSE(parse_bayer_pattern("bggr", nullptr));
  EXPECT_EQ(pattern, BayerPattern::kRggb);  // unchanged on failure

  InterleaveOrder order = InterleaveOrder::kLeftFirst;
  ASSERT_TRUE(parse_interleave_order("right_first", &order));
  EXPECT_EQ(order, InterleaveOrder::kRightFirst);
  ASSERT_TRUE(parse_interleave_order("left_first", &order));
  EXPECT_EQ(order, InterleaveOrder::kLeftFirst);
  EXPECT_FALSE(parse_interleave_order("left", &order));
  EXPECT_FALSE(parse_interleave_order(nullptr, &order));
  EXPECT_FALSE(parse_interleave_order("right_first", nullptr));
  EXPECT_EQ(order, InterleaveOrder::kLeftFirst);
}

TEST(StereoDecoder, InterleavedFourByTwoGoesToTheSideTheOrderSays) {
  // Row-major (L, R) byte pairs: left = 10 r + c + 1, right = 100 + 10 r + c.
  const std::uint8_t bytes[16] = {1,  100, 2,  101, 3,  102, 4,  103,
                                  11, 110, 12, 111, 13, 112, 14, 113};
  RawFrame frame;
  frame.data = bytes;
  frame.bytes = sizeof(bytes);
  frame.width = 4;
  frame.height = 2;
  frame.stride = 8;
  frame.format = PixelFormat::kStereoInterleaved16;
  const std::uint8_t left_expected[8] = {1, 2, 3, 4, 11, 12, 13, 14};
  const std::uint8_t right_expected[8] = {100, 101, 102, 103, 110, 111, 112, 113};
  for (const InterleaveOrder order : {InterleaveOrder::kLeftFirst, InterleaveOrder::kRightFirst}) {
    StereoDecoder decoder;
    StereoDecoderOptions options;
    options.width = 4;
    options.height = 2;
    options.order = order;
    ASSERT_TRUE(decoder.init(options).ok());
    cv::Mat left;
    cv::Mat right;
    ASSERT_TRUE(decoder.allocate_output(&left).ok());
    ASSERT_TRUE(decoder.allocate_output(&right).ok());
    ASSERT_EQ(left.cols, 4);
    ASSERT_EQ(left.rows, 2);
    const Status status = decoder.decode(frame, left, right);
    ASSERT_TRUE(status.ok()) << status.message();
    const bool left_first = order == InterleaveOrder::kLeftFirst;
    for (int k = 0; k < 8; ++k) {
      EXPECT_EQ(left.at<std::uint8_t>(k / 4, k % 4),
                left_first ? left_expected[k] : right_expected[k])
          << k;
      EXPECT_EQ(right.at<std::uint8_t>(k / 4, k % 4),
                left_first ? right_expected[k] : left_expected[k])
          << k;
    }
  }
}

TEST(StereoDecoder, PaddedStridesAndRoiOutputs) {
  const cv::Mat first = pseudo_random_image(13, 7, 1);
  const cv::Mat second = pseudo_random_image(13, 7, 2);
  StereoDecoderOptions options;
  options.width = 13;
  options.height = 7;
  StereoDecoder decoder;
  ASSERT_TRUE(decoder.init(options).ok());
  // Outputs: ROIs of larger images (not continuous); the surroundings must stay 7.
  cv::Mat left_canvas(9, 20, CV_8UC1, cv::Scalar(7));
  cv::Mat right_canvas(9, 20, CV_8UC1, cv::Scalar(7));
  cv::Mat left = left_canvas(cv::Rect(3, 1, 13, 7));
  cv::Mat right = right_canvas(cv::Rect(5, 2, 13, 7));
  ASSERT_FALSE(left.isContinuous());

  const FrameBuffer interleaved = interleaved_frame(first, second, 6);
  ASSERT_TRUE(decoder.decode(interleaved.frame, left, right).ok());
  EXPECT_TRUE(same(left, first));
  EXPECT_TRUE(same(right, second));
  EXPECT_EQ(cv::countNonZero(left_canvas != 7), cv::countNonZero(left != 7));
  EXPECT_EQ(cv::countNonZero(right_canvas != 7), cv::countNonZero(right != 7));

  // Planar: left plane then right plane, rows 5 bytes longer than the image.
  const FrameBuffer planar = planar_frame(second, first, 5);
  ASSERT_TRUE(decoder.decode(planar.frame, left, right).ok());
  EXPECT_TRUE(same(left, second));
  EXPECT_TRUE(same(right, first));
  EXPECT_EQ(cv::countNonZero(left_canvas != 7), cv::countNonZero(left != 7));

  // Bayer: the same as demosaicing each deinterleaved plane.
  options.bayer = BayerPattern::kGrbg;
  options.order = InterleaveOrder::kRightFirst;
  ASSERT_TRUE(decoder.init(options).ok());
  ASSERT_TRUE(decoder.decode(interleaved.frame, left, right).ok());
  EXPECT_TRUE(same(left, demosaic_grey(second, BayerPattern::kGrbg)));
  EXPECT_TRUE(same(right, demosaic_grey(first, BayerPattern::kGrbg)));
  EXPECT_EQ(cv::countNonZero(right_canvas != 7), cv::countNonZero(right != 7));
  ASSERT_TRUE(decoder.decode(planar.frame, left, right).ok());
  EXPECT_TRUE(same(left, demosaic_grey(second, BayerPattern::kGrbg)));
  EXPECT_TRUE(same(right, demosaic_grey(first, BayerPattern::kGrbg)));
}

TEST(Demosaic, UniformColourIsReproducedEverywhereInEveryPattern) {
  constexpr int kWidth = 10;
  constexpr int kHeight = 8;
  const Rgb colour{200, 100, 50};
  const std::vector<Rgb> image(kWidth * kHeight, colour);
  const int expected_grey = luma(colour);
  EXPECT_EQ(expected_grey, 124);  // (77*200 + 150*100 + 29*50 + 128) >> 8
  for (const BayerPattern pattern : kPatterns) {
    SCOPED_TRACE(bayer_pattern_name(pattern));
    const cv::Mat raw = mosaic(image, kWidth, kHeight, pattern);
    const cv::Mat rgb = demosaic_rgb(raw, pattern);
    const cv::Mat grey = demosaic_grey(raw, pattern);
    for (int r = 0; r < kHeight; ++r) {
      for (int c = 0; c < kWidth; ++c) {
        const Rgb got = rgb_at(rgb, r, c);
        EXPECT_EQ(got.red, 200) << r << "," << c;
        EXPECT_EQ(got.green, 100) << r << "," << c;
        EXPECT_EQ(got.blue, 50) << r << "," << c;
        EXPECT_EQ(grey.at<std::uint8_t>(r, c), expected_grey) << r << "," << c;
      }
    }
  }
}

TEST(Demosaic, LinearRampsAreExactInTheInterior) {
  // Each channel a different linear function: bilinear interpolation of a linear function is
  // exact, so every interior pixel must give back the ramp itself.
  constexpr int kWidth = 40;
  constexpr int kHeight = 12;
  const auto ramp = [](int r, int c, bool vertical) {
    const int t = vertical ? r : c;
    return Rgb{4 * t + 10, 2 * t + 20, 3 * t + 5};
  };
  for (const bool vertical : {false, true}) {
    std::vector<Rgb> image(kWidth * kHeight);
    for (int r = 0; r < kHeight; ++r) {
      for (int c = 0; c < kWidth; ++c) {
        image[static_cast<std::size_t>(r * kWidth + c)] = ramp(r, c, vertical);
      }
    }
    for (const BayerPattern pattern : kPatterns) {
      SCOPED_TRACE(std::string(bayer_pattern_name(pattern)) + (vertical ? " vertical" : ""));
      const cv::Mat raw = mosaic(image, kWidth, kHeight, pattern);
      const cv::Mat rgb = demosaic_rgb(raw, pattern);
      const cv::Mat grey = demosaic_grey(raw, pattern);
      for (int r = 1; r + 1 < kHeight; ++r) {
        for (int c = 1; c + 1 < kWidth; ++c) {
          const Rgb expected = ramp(r, c, vertical);
          const Rgb got = rgb_at(rgb, r, c);
          ASSERT_EQ(got.red, expected.red) << r << "," << c;
          ASSERT_EQ(got.green, expected.green) << r << "," << c;
          ASSERT_EQ(got.blue, expected.blue) << r << "," << c;
          ASSERT_EQ(grey.at<std::uint8_t>(r, c), luma(expected)) << r << "," << c;
        }
      }
    }
  }
}

TEST(Demosaic, MatchesTheNeighbourSearchReferenceIncludingBordersAndOddSizes) {
  const int sizes[][2] = {{2, 2}, {3, 2}, {2, 3}, {7, 5}, {16, 9}, {33, 20}};
  for (const auto& size : sizes) {
    const cv::Mat raw =
        pseudo_random_image(size[0], size[1], 7U + static_cast<std::uint32_t>(size[0]));
    for (const BayerPattern pattern : kPatterns) {
      SCOPED_TRACE(std::string(bayer_pattern_name(pattern)) + " " + std::to_string(size[0]) + "x" +
                   std::to_string(size[1]));
      const cv::Mat rgb = demosaic_rgb(raw, pattern);
      const cv::Mat grey = demosaic_grey(raw, pattern);
      for (int r = 0; r < raw.rows; ++r) {
        for (int c = 0; c < raw.cols; ++c) {
          const Rgb expected = reference_demosaic(raw, pattern, r, c);
          const Rgb got = rgb_at(rgb, r, c);
          ASSERT_EQ(got.red, expected.red) << r << "," << c;
          ASSERT_EQ(got.green, expected.green) << r << "," << c;
          ASSERT_EQ(got.blue, expected.blue) << r << "," << c;
          ASSERT_EQ(grey.at<std::uint8_t>(r, c), luma(expected)) << r << "," << c;
        }
      }
    }
  }
}

TEST(Demosaic, AWrongPatternSwapsRedAndBlue) {
  constexpr int kWidth = 8;
  constexpr int kHeight = 6;
  const std::vector<Rgb> image(kWidth * kHeight, Rgb{200, 100, 50});
  const cv::Mat raw = mosaic(image, kWidth, kHeight, BayerPattern::kRggb);
  const cv::Mat rgb = demosaic_rgb(raw, BayerPattern::kBggr);
  const cv::Mat grey = demosaic_grey(raw, BayerPattern::kBggr);
  for (int r = 0; r < kHeight; ++r) {
    for (int c = 0; c < kWidth; ++c) {
      const Rgb got = rgb_at(rgb, r, c);
      EXPECT_EQ(got.red, 50);
      EXPECT_EQ(got.green, 100);
      EXPECT_EQ(got.blue, 200);
      EXPECT_EQ(grey.at<std::uint8_t>(r, c), 96);  // (77*50 + 150*100 + 29*200 + 128) >> 8
    }
  }
  EXPECT_NE(luma({50, 100, 200}), luma({200, 100, 50}));
  // Decoding with the right pattern through the decoder gives the right grey.
  StereoDecoderOptions options;
  options.width = kWidth;
  options.height = kHeight;
  options.bayer = BayerPattern::kRggb;
  StereoDecoder decoder;
  ASSERT_TRUE(decoder.init(options).ok());
  cv::Mat left;
  cv::Mat right;
  ASSERT_TRUE(decoder.allocate_output(&left).ok());
  ASSERT_TRUE(decoder.allocate_output(&right).ok());
  const FrameBuffer frame = interleaved_frame(raw, raw, 0);
  ASSERT_TRUE(decoder.decode(frame.frame, left, right).ok());
  EXPECT_EQ(cv::countNonZero(left != 124), 0);
  EXPECT_EQ(cv::countNonZero(right != 124), 0);
}

TEST(Demosaic, InvalidArgumentsWriteNothing) {
  const cv::Mat raw = pseudo_random_image(4, 4, 3);
  cv::Mat grey(4, 4, CV_8UC1, cv::Scalar(9));
  demosaic_bilinear_grey(raw.data, 4, 4, 4, BayerPattern::kNone, grey.data, 4);
  demosaic_bilinear_grey(raw.data, 4, 1, 4, BayerPattern::kRggb, grey.data, 4);
  demosaic_bilinear_grey(raw.data, 4, 4, 1, BayerPattern::kRggb, grey.data, 4);
  EXPECT_EQ(cv::countNonZero(grey != 9), 0);
}

// ---------------------------------------------------------------------------------------------
// Validation.

class StereoDecoderValidation : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.width = 8;
    options_.height = 4;
    options_.bayer = BayerPattern::kRggb;
    ASSERT_TRUE(decoder_.init(options_).ok());
    left_ = cv::Mat(4, 8, CV_8UC1, cv::Scalar(7));
    right_ = cv::Mat(4, 8, CV_8UC1, cv::Scalar(7));
    buffer_ = interleaved_frame(pseudo_random_image(8, 4, 5), pseudo_random_image(8, 4, 6), 0);
  }

  // Decodes `frame`, expects `code` with every fragment in the message and untouched outputs.
  void expect_failure(const RawFrame& frame, StatusCode code,
                      std::initializer_list<const char*> fragments) {
    const Status status = decoder_.decode(frame, left_, right_);
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.code(), code) << status.message();
    for (const char* fragment : fragments) {
      EXPECT_NE(std::strstr(status.message(), fragment), nullptr)
          << "'" << fragment << "' not in: " << status.message();
    }
    if (left_.type() == CV_8UC1 && !left_.empty()) {
      EXPECT_EQ(cv::countNonZero(left_ != 7), 0);
    }
    if (right_.type() == CV_8UC1 && !right_.empty()) {
      EXPECT_EQ(cv::countNonZero(right_ != 7), 0);
    }
  }

  StereoDecoderOptions options_;
  StereoDecoder decoder_;
  cv::Mat left_;
  cv::Mat right_;
  FrameBuffer buffer_;
};

TEST_F(StereoDecoderValidation, TheValidFrameDecodes) {
  ASSERT_TRUE(decoder_.decode(buffer_.frame, left_, right_).ok());
  EXPECT_GT(cv::countNonZero(left_ != 7), 0);
}

TEST_F(StereoDecoderValidation, DecodeBeforeInit) {
  StereoDecoder fresh;
  const Status status = fresh.decode(buffer_.frame, left_, right_);
  EXPECT_EQ(status.code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(cv::countNonZero(left_ != 7), 0);
  cv::Mat image;
  EXPECT_EQ(fresh.allocate_output(&image).code(), StatusCode::kFailedPrecondition);
}

TEST_F(StereoDecoderValidation, GreyEightIsRejected) {
  RawFrame frame = buffer_.frame;
  frame.format = PixelFormat::kGrey8;
  frame.stride = 8;
  expect_failure(frame, StatusCode::kInvalidArgument,
                 {"grey-8 is a mono format; the stereo pipeline needs stereo-interleaved-16 or "
                  "stereo-planar-8"});
  frame.format = static_cast<PixelFormat>(9);
  expect_failure(frame, StatusCode::kInvalidArgument, {"pixel format 9"});
}

TEST_F(StereoDecoderValidation, SizeMismatch) {
  RawFrame frame = buffer_.frame;
  frame.width = 6;
  expect_failure(frame, StatusCode::kInvalidArgument, {"size 6x4", "configured 8x4"});
  frame.width = 8;
  frame.height = 5;
  expect_failure(frame, StatusCode::kInvalidArgument, {"size 8x5", "configured 8x4"});
}

TEST_F(StereoDecoderValidation, NullData) {
  RawFrame frame = buffer_.frame;
  frame.data = nullptr;
  expect_failure(frame, StatusCode::kInvalidArgument, {"data is null"});
}

TEST_F(StereoDecoderValidation, StrideBelowTheRow) {
  RawFrame frame = buffer_.frame;
  frame.stride = 15;
  expect_failure(frame, StatusCode::kInvalidArgument,
                 {"stride 15 bytes", "16 bytes", "stereo-interleaved-16"});
  frame.format = PixelFormat::kStereoPlanar8;
  frame.stride = 7;
  expect_failure(frame, StatusCode::kInvalidArgument, {"stride 7 bytes", "8 bytes", "planar"});
}

TEST_F(StereoDecoderValidation, TooFewBytes) {
  RawFrame frame = buffer_.frame;
  frame.bytes = 16 * 4 - 1;
  expect_failure(frame, StatusCode::kInvalidArgument, {"bytes 63", "stride 16 x 4 rows"});
  // Planar needs two planes: 8 rows of 8 bytes.
  frame.format = PixelFormat::kStereoPlanar8;
  frame.stride = 8;
  frame.bytes = 63;
  expect_failure(frame, StatusCode::kInvalidArgument, {"bytes 63", "stride 8 x 8 rows"});
  // A stride so large that stride x rows overflows is caught too.
  frame.stride = std::numeric_limits<std::size_t>::max() / 2;
  expect_failure(frame, StatusCode::kInvalidArgument, {"bytes 63"});
}

TEST_F(StereoDecoderValidation, BadOutputs) {
  cv::Mat colour(4, 8, CV_8UC3, cv::Scalar::all(7));
  std::swap(left_, colour);
  expect_failure(buffer_.frame, StatusCode::kInvalidArgument, {"left output", "CV_8UC1 8x4"});
  std::swap(left_, colour);
  cv::Mat small(4, 7, CV_8UC1, cv::Scalar(7));
  std::swap(right_, small);
  expect_failure(buffer_.frame, StatusCode::kInvalidArgument, {"right output", "7x4"});
  std::swap(right_, small);
  cv::Mat empty;
  std::swap(right_, empty);
  expect_failure(buffer_.frame, StatusCode::kInvalidArgument, {"right output", "0x0"});
  std::swap(right_, empty);
  cv::Mat alias = left_;
  const Status status = decoder_.decode(buffer_.frame, left_, alias);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(status.message(), "share"), nullptr) << status.message();
  EXPECT_EQ(cv::countNonZero(left_ != 7), 0);
}

TEST(StereoDecoderInit, RejectsBadOptions) {
  StereoDecoder decoder;
  StereoDecoderOptions options;
  options.width = 0;
  EXPECT_EQ(decoder.init(options).code(), StatusCode::kInvalidArgument);
  options.width = 1;
  options.height = 1;
  EXPECT_TRUE(decoder.init(options).ok());  // grey: 1x1 is fine
  options.bayer = BayerPattern::kBggr;
  const Status small = decoder.init(options);
  EXPECT_EQ(small.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(small.message(), "1x1"), nullptr) << small.message();
  options.width = 40000;
  options.height = 10;
  EXPECT_EQ(decoder.init(options).code(), StatusCode::kInvalidArgument);
  options.width = 10;
  options.bayer = static_cast<BayerPattern>(17);
  EXPECT_EQ(decoder.init(options).code(), StatusCode::kInvalidArgument);
  options.bayer = BayerPattern::kNone;
  options.order = static_cast<InterleaveOrder>(5);
  EXPECT_EQ(decoder.init(options).code(), StatusCode::kInvalidArgument);
  // A failed init leaves the decoder uninitialised.
  cv::Mat image;
  EXPECT_EQ(decoder.allocate_output(&image).code(), StatusCode::kFailedPrecondition);
}

// ---------------------------------------------------------------------------------------------

TEST(StereoDecoder, NoAllocationOverAHundredVgaFramesOnEveryPath) {
  ASSERT_TRUE(test::allocation_counting_active());
  constexpr int kWidth = 640;
  constexpr int kHeight = 480;
  const cv::Mat first = pseudo_random_image(kWidth, kHeight, 11);
  const cv::Mat second = pseudo_random_image(kWidth, kHeight, 12);
  const FrameBuffer interleaved = interleaved_frame(first, second, 0);
  const FrameBuffer planar = planar_frame(first, second, 32);
  for (const BayerPattern bayer : {BayerPattern::kNone, BayerPattern::kGbrg}) {
    StereoDecoderOptions options;
    options.width = kWidth;
    options.height = kHeight;
    options.bayer = bayer;
    options.order = InterleaveOrder::kRightFirst;
    StereoDecoder decoder;
    ASSERT_TRUE(decoder.init(options).ok());
    cv::Mat left;
    cv::Mat right;
    ASSERT_TRUE(decoder.allocate_output(&left).ok());
    ASSERT_TRUE(decoder.allocate_output(&right).ok());
    for (const FrameBuffer* buffer : {&interleaved, &planar}) {
      SCOPED_TRACE(std::string(bayer_pattern_name(bayer)) + " " +
                   pixel_format_name(buffer->frame.format));
      RawFrame frame = buffer->frame;
      int failures = 0;
      const test::AllocationGuard guard;
      for (int k = 0; k < 100; ++k) {
        frame.sequence = static_cast<std::uint64_t>(k);
        failures += decoder.decode(frame, left, right).ok() ? 0 : 1;
      }
      EXPECT_EQ(guard.allocations(), 0U);
      EXPECT_EQ(failures, 0);
      const bool swapped = buffer == &interleaved;  // right_first swaps only interleaved frames
      const cv::Mat& left_source = swapped ? second : first;
      const cv::Mat& right_source = swapped ? first : second;
      if (bayer == BayerPattern::kNone) {
        EXPECT_TRUE(same(left, left_source));
        EXPECT_TRUE(same(right, right_source));
      } else {
        EXPECT_TRUE(same(left, demosaic_grey(left_source, bayer)));
        EXPECT_TRUE(same(right, demosaic_grey(right_source, bayer)));
      }
    }
    // Failing frames do not allocate either (the Status message is inline).
    RawFrame bad = interleaved.frame;
    bad.stride = 3;
    const test::AllocationGuard guard;
    EXPECT_FALSE(decoder.decode(bad, left, right).ok());
    EXPECT_EQ(guard.allocations(), 0U);
  }
}

}  // namespace
}  // namespace lcv
