#include "lcv/capture/stereo_decoder.hpp"

#include <cstring>
#include <limits>
#include <new>

namespace lcv {

namespace {

// Largest image side init() accepts: above any camera the pipeline supports, and small enough that
// sizes fit cv::Mat's int and a side times 2 bytes fits 32 bits comfortably.
constexpr std::uint32_t kMaxImageSide = 32768;

// ITU-R BT.601 luma weights in 8-bit fixed point (0.299, 0.587, 0.114 times 256, summing to 256).
constexpr std::uint32_t kLumaRed = 77;
constexpr std::uint32_t kLumaGreen = 150;
constexpr std::uint32_t kLumaBlue = 29;
constexpr std::uint32_t kLumaRound = 128;
constexpr std::uint32_t kLumaShift = 8;
static_assert(kLumaRed + kLumaGreen + kLumaBlue == 1U << kLumaShift, "luma weights sum to 1");

// Where the red sample of a pattern's top-left 2x2 cell lies; blue is the diagonally opposite one
// and green fills the other two.
struct RedPosition {
  std::uint32_t row;
  std::uint32_t column;
};

RedPosition red_position(BayerPattern pattern) noexcept {
  switch (pattern) {
    case BayerPattern::kGrbg:
      return {0, 1};
    case BayerPattern::kGbrg:
      return {1, 0};
    case BayerPattern::kBggr:
      return {1, 1};
    case BayerPattern::kRggb:
    case BayerPattern::kNone:
      break;
  }
  return {0, 0};
}

bool is_valid(BayerPattern pattern) noexcept {
  switch (pattern) {
    case BayerPattern::kNone:
    case BayerPattern::kRggb:
    case BayerPattern::kGrbg:
    case BayerPattern::kGbrg:
    case BayerPattern::kBggr:
      return true;
  }
  return false;
}

// One row of a mosaic: its own row and the two rows around it (mirrored at the image border), and
// the column parity of its non-green samples. Its non-green colour is called "own" (red on a red
// row, blue on a blue row) and the non-green colour of the rows above and below "other". Green
// sits at the other column parity; above and below an own sample lie green samples, above and
// below a green sample lie other-colour samples.
struct MosaicRow {
  const std::uint8_t* __restrict above;
  const std::uint8_t* __restrict row;
  const std::uint8_t* __restrict below;
};

// The three colours at one pixel, as own / green / other.
struct Sample {
  std::uint32_t own;
  std::uint32_t green;
  std::uint32_t other;
};

// At an own-colour pixel x with horizontal neighbours `left` and `right` (x - 1 and x + 1, or
// their mirrors at the border): green is the mean of the 4 orthogonal neighbours, other the mean
// of the 4 diagonal ones.
inline Sample at_own(const MosaicRow& m, std::size_t left, std::size_t x, std::size_t right) {
  // Sums start from the unsigned rounding term so that no uint8 promotes to int.
  return {m.row[x], (2U + m.row[left] + m.row[right] + m.above[x] + m.below[x]) >> 2,
          (2U + m.above[left] + m.above[right] + m.below[left] + m.below[right]) >> 2};
}

// At a green pixel: own is the mean of the horizontal neighbours, other of the vertical ones.
inline Sample at_green(const MosaicRow& m, std::size_t left, std::size_t x, std::size_t right) {
  return {(1U + m.row[left] + m.row[right]) >> 1, m.row[x], (1U + m.above[x] + m.below[x]) >> 1};
}

// Output writers: one pixel from its (own, green, other) sample. `own_is_red` is fixed per row.
class GreyWriter {
 public:
  GreyWriter(std::uint8_t* out, bool own_is_red) noexcept
      : out_(out),
        own_weight_(own_is_red ? kLumaRed : kLumaBlue),
        other_weight_(own_is_red ? kLumaBlue : kLumaRed) {}
  void write(std::size_t x, const Sample& s) const noexcept {
    out_[x] = static_cast<std::uint8_t>(
        (own_weight_ * s.own + kLumaGreen * s.green + other_weight_ * s.other + kLumaRound) >>
        kLumaShift);
  }

 private:
  std::uint8_t* __restrict out_;
  std::uint32_t own_weight_;
  std::uint32_t other_weight_;
};

class RgbWriter {
 public:
  RgbWriter(std::uint8_t* out, bool own_is_red) noexcept
      : out_(out), red_is_own_(own_is_red ? 1U : 0U) {}
  void write(std::size_t x, const Sample& s) const noexcept {
    // Selects without a branch: red is own on red rows, other on blue rows.
    const std::uint32_t red = red_is_own_ * s.own + (1U - red_is_own_) * s.other;
    const std::uint32_t blue = s.own + s.other - red;
    std::uint8_t* pixel = out_ + 3 * x;
    pixel[0] = static_cast<std::uint8_t>(red);
    pixel[1] = static_cast<std::uint8_t>(s.green);
    pixel[2] = static_cast<std::uint8_t>(blue);
  }

 private:
  std::uint8_t* __restrict out_;
  std::uint32_t red_is_own_;
};

// One border pixel, whose kind (own or green) is decided at run time.
template <typename Writer>
inline void border_pixel(const MosaicRow& m, std::size_t left, std::size_t x, std::size_t right,
                         bool own, const Writer& writer) {
  writer.write(x, own ? at_own(m, left, x, right) : at_green(m, left, x, right));
}

// Interior pixels [1, width - 1) in pairs starting at column 1: the pair's first pixel is an own
// sample iff `kFirstIsOwn`, so the loop body has no colour branch.
template <bool kFirstIsOwn, typename Writer>
inline void interior_pixels(const MosaicRow& m, std::size_t width, const Writer& writer) {
  std::size_t x = 1;
  for (; x + 2 < width; x += 2) {
    if (kFirstIsOwn) {
      writer.write(x, at_own(m, x - 1, x, x + 1));
      writer.write(x + 1, at_green(m, x, x + 1, x + 2));
    } else {
      writer.write(x, at_green(m, x - 1, x, x + 1));
      writer.write(x + 1, at_own(m, x, x + 1, x + 2));
    }
  }
  if (x + 1 < width) {  // one interior pixel left (odd widths)
    writer.write(x, kFirstIsOwn ? at_own(m, x - 1, x, x + 1) : at_green(m, x - 1, x, x + 1));
  }
}

template <typename Writer, typename MakeWriter>
void demosaic(const std::uint8_t* source, std::size_t source_stride, std::uint32_t width,
              std::uint32_t height, BayerPattern pattern, const MakeWriter& make_writer) noexcept {
  if (width < 2 || height < 2 || pattern == BayerPattern::kNone || !is_valid(pattern)) {
    return;
  }
  const RedPosition red = red_position(pattern);
  const std::size_t columns = width;
  const std::size_t last = columns - 1;
  for (std::uint32_t y = 0; y < height; ++y) {
    // Reflect-101 rows: -1 reads 1, height reads height - 2.
    const std::uint32_t y_above = y == 0 ? 1U : y - 1U;
    const std::uint32_t y_below = y + 1U == height ? height - 2U : y + 1U;
    const MosaicRow m{source + std::size_t{y_above} * source_stride,
                      source + std::size_t{y} * source_stride,
                      source + std::size_t{y_below} * source_stride};
    const bool red_row = (y & 1U) == red.row;
    // Column parity of this row's non-green samples: red's on red rows, blue's (opposite) else.
    const std::uint32_t own_parity = red_row ? red.column : 1U - red.column;
    const Writer writer = make_writer(y, red_row);
    border_pixel(m, 1, 0, 1, own_parity == 0, writer);  // column -1 mirrors to 1
    if (own_parity == 1) {
      interior_pixels<true>(m, columns, writer);
    } else {
      interior_pixels<false>(m, columns, writer);
    }
    border_pixel(m, last - 1, last, last - 1, (last & 1U) == own_parity, writer);  // width -> w - 2
  }
}

bool equals(const char* a, const char* b) noexcept {
  return std::strcmp(a, b) == 0;
}

}  // namespace

bool parse_bayer_pattern(const char* text, BayerPattern* pattern) noexcept {
  if (text == nullptr || pattern == nullptr) {
    return false;
  }
  constexpr BayerPattern kAll[] = {BayerPattern::kNone, BayerPattern::kRggb, BayerPattern::kGrbg,
                                   BayerPattern::kGbrg, BayerPattern::kBggr};
  for (const BayerPattern candidate : kAll) {
    if (equals(text, bayer_pattern_name(candidate))) {
      *pattern = candidate;
      return true;
    }
  }
  return false;
}

const char* bayer_pattern_name(BayerPattern pattern) noexcept {
  switch (pattern) {
    case BayerPattern::kNone:
      return "none";
    case BayerPattern::kRggb:
      return "rggb";
    case BayerPattern::kGrbg:
      return "grbg";
    case BayerPattern::kGbrg:
      return "gbrg";
    case BayerPattern::kBggr:
      return "bggr";
  }
  return "unknown";
}

bool parse_interleave_order(const char* text, InterleaveOrder* order) noexcept {
  if (text == nullptr || order == nullptr) {
    return false;
  }
  if (equals(text, "left_first")) {
    *order = InterleaveOrder::kLeftFirst;
    return true;
  }
  if (equals(text, "right_first")) {
    *order = InterleaveOrder::kRightFirst;
    return true;
  }
  return false;
}

void demosaic_bilinear_grey(const std::uint8_t* source, std::size_t source_stride,
                            std::uint32_t width, std::uint32_t height, BayerPattern pattern,
                            std::uint8_t* grey, std::size_t grey_stride) noexcept {
  demosaic<GreyWriter>(source, source_stride, width, height, pattern,
                       [&](std::uint32_t y, bool red_row) {
                         return GreyWriter(grey + std::size_t{y} * grey_stride, red_row);
                       });
}

void demosaic_bilinear_rgb(const std::uint8_t* source, std::size_t source_stride,
                           std::uint32_t width, std::uint32_t height, BayerPattern pattern,
                           std::uint8_t* rgb, std::size_t rgb_stride) noexcept {
  demosaic<RgbWriter>(source, source_stride, width, height, pattern,
                      [&](std::uint32_t y, bool red_row) {
                        return RgbWriter(rgb + std::size_t{y} * rgb_stride, red_row);
                      });
}

void deinterleave_bytes(const std::uint8_t* source, std::size_t source_stride, std::uint32_t width,
                        std::uint32_t height, std::uint8_t* first, std::size_t first_stride,
                        std::uint8_t* second, std::size_t second_stride) noexcept {
  for (std::uint32_t y = 0; y < height; ++y) {
    const std::uint8_t* __restrict in = source + std::size_t{y} * source_stride;
    std::uint8_t* __restrict out_first = first + std::size_t{y} * first_stride;
    std::uint8_t* __restrict out_second = second + std::size_t{y} * second_stride;
    for (std::size_t x = 0; x < width; ++x) {
      out_first[x] = in[2 * x];
      out_second[x] = in[2 * x + 1];
    }
  }
}

Status StereoDecoder::init(const StereoDecoderOptions& options) {
  initialised_ = false;
  planes_.reset();
  const std::uint32_t minimum = options.bayer == BayerPattern::kNone ? 1U : 2U;
  if (options.width < minimum || options.height < minimum || options.width > kMaxImageSide ||
      options.height > kMaxImageSide) {
    return Status::error(StatusCode::kInvalidArgument,
                         "StereoDecoder: size %ux%u outside [%u, %u] per side (Bayer '%s')",
                         options.width, options.height, minimum, kMaxImageSide,
                         bayer_pattern_name(options.bayer));
  }
  if (!is_valid(options.bayer)) {
    return Status::error(StatusCode::kInvalidArgument, "StereoDecoder: unknown Bayer pattern %d",
                         static_cast<int>(options.bayer));
  }
  if (options.order != InterleaveOrder::kLeftFirst &&
      options.order != InterleaveOrder::kRightFirst) {
    return Status::error(StatusCode::kInvalidArgument, "StereoDecoder: unknown interleave order %d",
                         static_cast<int>(options.order));
  }
  if (options.bayer != BayerPattern::kNone) {
    const std::size_t bytes = 2U * std::size_t{options.width} * std::size_t{options.height};
    planes_.reset(new (std::nothrow) std::uint8_t[bytes]);
    if (!planes_) {
      return Status::error(StatusCode::kCapacityExceeded,
                           "StereoDecoder: cannot allocate %zu bytes of Bayer planes", bytes);
    }
  }
  options_ = options;
  initialised_ = true;
  return Status();
}

namespace {

// Checks one output image; `name` is "left" or "right".
Status check_output(const cv::Mat& image, const char* name, std::uint32_t width,
                    std::uint32_t height) noexcept {
  if (image.type() != CV_8UC1 || image.dims != 2 || image.data == nullptr ||
      image.cols != static_cast<int>(width) || image.rows != static_cast<int>(height)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "StereoDecoder: %s output must be a CV_8UC1 %ux%u image, got type %d "
                         "%dx%d (allocate it once with allocate_output())",
                         name, width, height, image.type(), image.cols, image.rows);
  }
  return Status();
}

void copy_rows(const std::uint8_t* source, std::size_t source_stride, std::uint32_t width,
               std::uint32_t height, std::uint8_t* target, std::size_t target_stride) noexcept {
  for (std::uint32_t y = 0; y < height; ++y) {
    std::memcpy(target + std::size_t{y} * target_stride, source + std::size_t{y} * source_stride,
                width);
  }
}

}  // namespace

Status StereoDecoder::decode(const RawFrame& frame, cv::Mat& left, cv::Mat& right) noexcept {
  if (!initialised_) {
    return Status::error(StatusCode::kFailedPrecondition, "StereoDecoder: decode() before init()");
  }
  if (frame.format == PixelFormat::kGrey8) {
    return Status::error(StatusCode::kInvalidArgument,
                         "StereoDecoder: frame %llu: grey-8 is a mono format; the stereo pipeline "
                         "needs stereo-interleaved-16 or stereo-planar-8",
                         static_cast<unsigned long long>(frame.sequence));
  }
  if (frame.format != PixelFormat::kStereoInterleaved16 &&
      frame.format != PixelFormat::kStereoPlanar8) {
    return Status::error(
        StatusCode::kInvalidArgument, "StereoDecoder: frame %llu: unknown pixel format %d",
        static_cast<unsigned long long>(frame.sequence), static_cast<int>(frame.format));
  }
  const char* const format_name = pixel_format_name(frame.format);
  const auto sequence = static_cast<unsigned long long>(frame.sequence);
  if (frame.width != options_.width || frame.height != options_.height) {
    return Status::error(StatusCode::kInvalidArgument,
                         "StereoDecoder: frame %llu: size %ux%u differs from the configured %ux%u",
                         sequence, frame.width, frame.height, options_.width, options_.height);
  }
  if (frame.data == nullptr) {
    return Status::error(StatusCode::kInvalidArgument, "StereoDecoder: frame %llu: data is null",
                         sequence);
  }
  const std::size_t row_bytes = pixel_format_row_bytes(frame.format, frame.width);
  if (frame.stride < row_bytes) {
    return Status::error(StatusCode::kInvalidArgument,
                         "StereoDecoder: frame %llu: stride %zu bytes is below the %zu bytes of a "
                         "%u-pixel %s row",
                         sequence, frame.stride, row_bytes, frame.width, format_name);
  }
  const std::size_t rows = pixel_format_rows(frame.format, frame.height);
  if (frame.stride > frame.bytes / rows) {  // bytes < stride * rows, without overflow
    return Status::error(StatusCode::kInvalidArgument,
                         "StereoDecoder: frame %llu: bytes %zu is below stride %zu x %zu rows of "
                         "%s",
                         sequence, frame.bytes, frame.stride, rows, format_name);
  }
  LCV_RETURN_IF_ERROR(check_output(left, "left", options_.width, options_.height));
  LCV_RETURN_IF_ERROR(check_output(right, "right", options_.width, options_.height));
  if (left.data == right.data) {
    return Status::error(StatusCode::kInvalidArgument,
                         "StereoDecoder: left and right outputs share the same pixels");
  }

  const std::uint32_t width = options_.width;
  const std::uint32_t height = options_.height;
  std::uint8_t* const left_pixels = left.data;
  std::uint8_t* const right_pixels = right.data;
  const std::size_t left_stride = left.step[0];
  const std::size_t right_stride = right.step[0];
  const BayerPattern bayer = options_.bayer;

  if (frame.format == PixelFormat::kStereoInterleaved16) {
    const bool left_first = options_.order == InterleaveOrder::kLeftFirst;
    if (bayer == BayerPattern::kNone) {
      deinterleave_bytes(
          frame.data, frame.stride, width, height, left_first ? left_pixels : right_pixels,
          left_first ? left_stride : right_stride, left_first ? right_pixels : left_pixels,
          left_first ? right_stride : left_stride);
      return Status();
    }
    const std::size_t plane_bytes = std::size_t{width} * std::size_t{height};
    std::uint8_t* const first = planes_.get();
    std::uint8_t* const second = first + plane_bytes;
    deinterleave_bytes(frame.data, frame.stride, width, height, first, width, second, width);
    demosaic_bilinear_grey(first, width, width, height, bayer,
                           left_first ? left_pixels : right_pixels,
                           left_first ? left_stride : right_stride);
    demosaic_bilinear_grey(second, width, width, height, bayer,
                           left_first ? right_pixels : left_pixels,
                           left_first ? right_stride : left_stride);
    return Status();
  }

  // kStereoPlanar8: the left plane's `height` rows, then the right plane's.
  const std::uint8_t* const left_plane = frame.data;
  const std::uint8_t* const right_plane = frame.data + std::size_t{height} * frame.stride;
  if (bayer == BayerPattern::kNone) {
    copy_rows(left_plane, frame.stride, width, height, left_pixels, left_stride);
    copy_rows(right_plane, frame.stride, width, height, right_pixels, right_stride);
  } else {
    demosaic_bilinear_grey(left_plane, frame.stride, width, height, bayer, left_pixels,
                           left_stride);
    demosaic_bilinear_grey(right_plane, frame.stride, width, height, bayer, right_pixels,
                           right_stride);
  }
  return Status();
}

Status StereoDecoder::allocate_output(cv::Mat* image) const {
  if (!initialised_) {
    return Status::error(StatusCode::kFailedPrecondition,
                         "StereoDecoder: allocate_output() before init()");
  }
  if (image == nullptr) {
    return Status::error(StatusCode::kInvalidArgument, "StereoDecoder: allocate_output(nullptr)");
  }
  try {
    image->create(static_cast<int>(options_.height), static_cast<int>(options_.width), CV_8UC1);
  } catch (const cv::Exception& error) {
    return Status::error(StatusCode::kCapacityExceeded, "StereoDecoder: %s", error.what());
  }
  return Status();
}

}  // namespace lcv
