#include "replay_layouts.hpp"

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <system_error>

#include <sys/stat.h>

#include <filesystem>
#include <opencv2/core.hpp>

#include "lcv/capture/pgm.hpp"
#include "lcv/core/det_math.hpp"
#include "lcv/core/yaml.hpp"
#include "lcv/evaluation/route.hpp"

namespace lcv::port::replay_detail {
namespace {

bool blank(const std::string& line) {
  return line.find_first_not_of(" \t\r") == std::string::npos;
}

const char* skip_spaces(const char* cursor) noexcept {
  while (*cursor == ' ' || *cursor == '\t' || *cursor == '\r') {
    ++cursor;
  }
  return cursor;
}

std::string trimmed(const std::string& text) {
  const std::size_t first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) {
    return std::string();
  }
  const std::size_t last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

std::string six_digit_name(std::size_t index, const char* extension) {
  char name[48];
  std::snprintf(name, sizeof(name), "%06zu%s", index, extension);
  return name;
}

// The files "<digits><extension>" in `dir`: how many, and the highest index among them.
struct IndexedFiles {
  std::size_t files = 0;
  std::uint64_t highest = 0;
  std::string highest_name;
};

IndexedFiles scan_indexed_files(const std::string& dir, const std::string& extension) {
  IndexedFiles result;
  std::error_code error;
  for (std::filesystem::directory_iterator it(dir, error), end; !error && it != end;
       it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= extension.size() ||
        name.compare(name.size() - extension.size(), extension.size(), extension) != 0) {
      continue;
    }
    const std::string stem = name.substr(0, name.size() - extension.size());
    if (stem.empty() || stem.size() > 12 ||
        stem.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    const std::uint64_t index = std::strtoull(stem.c_str(), nullptr, 10);
    if (result.files == 0 || index > result.highest) {
      result.highest = index;
      result.highest_name = name;
    }
    ++result.files;
  }
  return result;
}

// The frame count of a folder without times.txt: the highest file index plus one, where frames
// are numbered from 0. A few missing numbers are frames counted as missing at replay; an index
// beyond twice the number of files is a stray file (image_0/999999999999.pgm would otherwise
// make a frame table of 10^12 entries) and an error, found before anything is allocated.
Status count_frames_from_files(const std::string& dir, const std::string& extension,
                               std::size_t* count) {
  const IndexedFiles scan = scan_indexed_files(dir, extension);
  *count = 0;
  if (scan.files == 0) {
    return Status();
  }
  if (scan.highest >= 2 * static_cast<std::uint64_t>(scan.files)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "%s/%s: frame index %llu, but the folder holds only %zu %s files "
                         "(more than half the numbers would be missing frames): a stray file? "
                         "Frames are numbered from 000000; or list the frames in times.txt",
                         dir.c_str(), scan.highest_name.c_str(),
                         static_cast<unsigned long long>(scan.highest), scan.files,
                         extension.c_str());
  }
  *count = static_cast<std::size_t>(scan.highest) + 1;
  return Status();
}

std::uint64_t index_time_us(std::size_t index, double frame_rate_hz) {
  const double rate = frame_rate_hz > 0.0 ? frame_rate_hz : 10.0;
  return static_cast<std::uint64_t>(std::llround(static_cast<double>(index) * 1e6 / rate));
}

struct CsvImage {
  std::uint64_t timestamp_ns = 0;
  std::string file;
};

// A EuRoC camera data.csv: "#timestamp [ns],filename".
Status read_camera_csv(const std::string& path, std::vector<CsvImage>* images) {
  std::ifstream file(path);
  if (!file) {
    return Status::error(StatusCode::kNotFound, "%s: cannot open the EuRoC image list",
                         path.c_str());
  }
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    if (blank(line) || line[line.find_first_not_of(" \t")] == '#') {
      continue;
    }
    const char* cursor = skip_spaces(line.c_str());
    char* end = nullptr;
    errno = 0;
    const unsigned long long timestamp = std::strtoull(cursor, &end, 10);
    if (end == cursor || errno != 0 || *cursor == '-') {
      return Status::error(StatusCode::kParseError,
                           "%s: line %zu: field 1 (timestamp [ns]): expected an unsigned integer",
                           path.c_str(), line_number);
    }
    cursor = skip_spaces(end);
    if (*cursor != ',') {
      return Status::error(StatusCode::kParseError,
                           "%s: line %zu: expected ',' and field 2 (filename) after the timestamp",
                           path.c_str(), line_number);
    }
    CsvImage image;
    image.timestamp_ns = timestamp;
    image.file = trimmed(cursor + 1);
    if (image.file.empty()) {
      return Status::error(StatusCode::kParseError, "%s: line %zu: field 2 (filename) is empty",
                           path.c_str(), line_number);
    }
    images->push_back(std::move(image));
  }
  return Status();
}

// EuRoC lists PNGs; lcv reads the PGM converted beside them.
std::string euroc_image_path(const std::string& camera_dir, const std::string& file) {
  std::string path = camera_dir + "/data/" + file;
  if (path.size() > 4 && path.compare(path.size() - 4, 4, ".png") == 0) {
    path.replace(path.size() - 4, 4, ".pgm");
  }
  return path;
}

struct GroundTruthSample {
  std::uint64_t timestamp_ns = 0;
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

// EuRoC state_groundtruth_estimate0/data.csv: timestamp, p_x, p_y, p_z, q_w, q_x, q_y, q_z, ...
Status read_euroc_ground_truth(const std::string& path, std::vector<GroundTruthSample>* samples) {
  std::ifstream file(path);
  if (!file) {
    return Status::error(StatusCode::kNotFound, "%s: cannot open the EuRoC ground truth",
                         path.c_str());
  }
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    if (blank(line) || line[line.find_first_not_of(" \t")] == '#') {
      continue;
    }
    const char* cursor = skip_spaces(line.c_str());
    char* end = nullptr;
    errno = 0;
    const unsigned long long timestamp = std::strtoull(cursor, &end, 10);
    if (end == cursor || errno != 0) {
      return Status::error(StatusCode::kParseError,
                           "%s: line %zu: field 1 (timestamp [ns]): expected an unsigned integer",
                           path.c_str(), line_number);
    }
    cursor = end;
    double values[7];  // p_x p_y p_z q_w q_x q_y q_z
    for (int field = 0; field < 7; ++field) {
      cursor = skip_spaces(cursor);
      if (*cursor != ',') {
        return Status::error(StatusCode::kParseError,
                             "%s: line %zu: field %d: expected ',' and a number", path.c_str(),
                             line_number, field + 2);
      }
      cursor = skip_spaces(cursor + 1);
      values[field] = std::strtod(cursor, &end);
      if (end == cursor || !std::isfinite(values[field])) {
        return Status::error(StatusCode::kParseError, "%s: line %zu: field %d: expected a number",
                             path.c_str(), line_number, field + 2);
      }
      cursor = end;
    }
    GroundTruthSample sample;
    sample.timestamp_ns = timestamp;
    sample.x = values[0];
    sample.y = values[1];
    const double w = values[3];
    const double qx = values[4];
    const double qy = values[5];
    const double qz = values[6];
    // Yaw (rotation about the world z axis) of the quaternion, ZYX Euler convention.
    sample.yaw = det::atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
    if (!samples->empty() && samples->back().timestamp_ns >= timestamp) {
      return Status::error(StatusCode::kParseError,
                           "%s: line %zu: field 1 (timestamp): not after the previous line's",
                           path.c_str(), line_number);
    }
    samples->push_back(sample);
  }
  return Status();
}

GroundTruthPose interpolate_ground_truth(const std::vector<GroundTruthSample>& samples,
                                         std::uint64_t timestamp_ns) {
  GroundTruthPose pose;
  const auto after = std::lower_bound(
      samples.begin(), samples.end(), timestamp_ns,
      [](const GroundTruthSample& sample, std::uint64_t t) { return sample.timestamp_ns < t; });
  if (after == samples.end()) {
    return pose;
  }
  if (after->timestamp_ns == timestamp_ns) {
    pose = {true, after->x, after->y, after->yaw};
    return pose;
  }
  if (after == samples.begin()) {
    return pose;
  }
  const GroundTruthSample& a = *(after - 1);
  const GroundTruthSample& b = *after;
  if (b.timestamp_ns - a.timestamp_ns > kEurocGroundTruthMaxGapNs) {
    return pose;
  }
  const double s = static_cast<double>(timestamp_ns - a.timestamp_ns) /
                   static_cast<double>(b.timestamp_ns - a.timestamp_ns);
  const double yaw_step = std::remainder(b.yaw - a.yaw, 2.0 * M_PI);
  pose.valid = true;
  pose.x = a.x + s * (b.x - a.x);
  pose.y = a.y + s * (b.y - a.y);
  pose.yaw = std::remainder(a.yaw + s * yaw_step, 2.0 * M_PI);
  return pose;
}

}  // namespace

bool is_directory(const std::string& path) noexcept {
  struct stat info {};
  return ::stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode);
}

bool is_regular_file(const std::string& path) noexcept {
  struct stat info {};
  return ::stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

Status read_times_file(const std::string& path, std::vector<std::uint64_t>* times_us) {
  std::ifstream file(path);
  if (!file) {
    return Status::error(StatusCode::kNotFound, "%s: cannot open the times file", path.c_str());
  }
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    if (blank(line)) {
      continue;
    }
    const char* cursor = skip_spaces(line.c_str());
    char* end = nullptr;
    const double seconds = std::strtod(cursor, &end);
    if (end == cursor || !std::isfinite(seconds) || seconds < 0.0) {
      return Status::error(StatusCode::kParseError,
                           "%s: line %zu: field 1 (time [s]): expected a non-negative number",
                           path.c_str(), line_number);
    }
    if (*skip_spaces(end) != '\0') {
      return Status::error(StatusCode::kParseError,
                           "%s: line %zu: unexpected text after the time (one number per line)",
                           path.c_str(), line_number);
    }
    times_us->push_back(static_cast<std::uint64_t>(std::llround(seconds * 1e6)));
  }
  return Status();
}

Status first_image_size(const std::string& dataset, const Sequence& sequence, std::uint32_t* width,
                        std::uint32_t* height) {
  Status first_failure;
  for (const ReplayCamera::Entry& entry : sequence.entries) {
    if (entry.defect != kNoDefect) {
      continue;
    }
    PgmHeader header;
    Status status = read_pgm_header(entry.left_path.c_str(), &header);
    if (status.ok() && header.max_value > 255) {
      status = Status::error(StatusCode::kInvalidArgument,
                             "%s: a 16-bit image (maximum value %u); replay takes 8-bit grey",
                             entry.left_path.c_str(), header.max_value);
    }
    if (status.ok()) {
      *width = header.width;
      *height = header.height;
      return Status();
    }
    if (first_failure.ok()) {
      first_failure = status;
    }
  }
  return Status::error(StatusCode::kNotFound, "%s: no readable 8-bit left image in %zu frames%s%s",
                       dataset.c_str(), sequence.entries.size(),
                       first_failure.ok() ? "" : "; first failure: ", first_failure.message());
}

Status read_kitti_sequence(const std::string& path, const ReplayOptions& options,
                           double frame_rate_hz, Sequence* sequence) {
  const std::string left_dir = path + "/image_0";
  const std::string right_dir = path + "/image_1";
  if (!is_directory(left_dir)) {
    return Status::error(StatusCode::kNotFound, "%s: no folder image_0/ (KITTI left images)",
                         path.c_str());
  }
  if (!is_directory(right_dir)) {
    return Status::error(StatusCode::kNotFound, "%s: no folder image_1/ (KITTI right images)",
                         path.c_str());
  }
  const std::string times_path = path + "/times.txt";
  std::vector<std::uint64_t> times_us;
  std::size_t count = 0;
  if (is_regular_file(times_path)) {
    LCV_RETURN_IF_ERROR(read_times_file(times_path, &times_us));
    count = times_us.size();
  } else {
    LCV_RETURN_IF_ERROR(count_frames_from_files(left_dir, ".pgm", &count));
  }
  if (scan_indexed_files(left_dir, ".pgm").files == 0 &&
      scan_indexed_files(left_dir, ".png").files > 0) {
    return Status::error(StatusCode::kNotFound,
                         "%s: image_0/ holds PNG images; convert them to PGM first (docs/"
                         "replay.md: mogrify -format pgm image_0/*.png image_1/*.png)",
                         path.c_str());
  }
  if (count == 0) {
    return Status::error(StatusCode::kNotFound,
                         "%s: empty KITTI sequence (no times.txt lines, no image_0/NNNNNN.pgm)",
                         path.c_str());
  }
  sequence->entries.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    ReplayCamera::Entry& entry = sequence->entries[i];
    const std::string name = six_digit_name(i, ".pgm");
    entry.left_path = left_dir + "/" + name;
    entry.right_path = right_dir + "/" + name;
    entry.timestamp_us = times_us.empty() ? index_time_us(i, frame_rate_hz) : times_us[i];
  }
  if (!options.ground_truth_path.empty()) {
    const Result<Route> route = load_kitti_route(options.ground_truth_path);
    if (!route.ok()) {
      return route.status();
    }
    if (route->poses.size() < count) {
      return Status::error(StatusCode::kInvalidArgument,
                           "%s: %zu poses for the %zu frames of %s (one pose per frame expected)",
                           options.ground_truth_path.c_str(), route->poses.size(), count,
                           path.c_str());
    }
    for (std::size_t i = 0; i < count; ++i) {
      const SE2& pose = route->poses[i];
      sequence->entries[i].ground_truth = {true, pose.translation().x(), pose.translation().y(),
                                           pose.angle()};
    }
  }
  sequence->format = PixelFormat::kStereoPlanar8;
  return first_image_size(path, *sequence, &sequence->width, &sequence->height);
}

Status read_euroc_sequence(const std::string& path, Sequence* sequence) {
  const std::string base = is_directory(path + "/mav0") ? path + "/mav0" : path;
  const std::string left_dir = base + "/cam0";
  const std::string right_dir = base + "/cam1";
  std::vector<CsvImage> left;
  std::vector<CsvImage> right;
  LCV_RETURN_IF_ERROR(read_camera_csv(left_dir + "/data.csv", &left));
  LCV_RETURN_IF_ERROR(read_camera_csv(right_dir + "/data.csv", &right));
  // Rows beyond the shorter list have no partner: they are not frames (euroc_micro's cam1 lists
  // four images more than cam0 and than its folder holds).
  const std::size_t count = std::min(left.size(), right.size());
  if (count == 0) {
    return Status::error(StatusCode::kNotFound, "%s: empty EuRoC sequence (no rows in data.csv)",
                         left_dir.c_str());
  }
  std::vector<GroundTruthSample> ground_truth;
  const std::string ground_truth_path = base + "/state_groundtruth_estimate0/data.csv";
  if (is_regular_file(ground_truth_path)) {
    LCV_RETURN_IF_ERROR(read_euroc_ground_truth(ground_truth_path, &ground_truth));
  }
  sequence->entries.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    ReplayCamera::Entry& entry = sequence->entries[i];
    const std::uint64_t timestamp_ns = left[i].timestamp_ns;
    const std::uint64_t right_ns = right[i].timestamp_ns;
    entry.left_path = euroc_image_path(left_dir, left[i].file);
    entry.right_path = euroc_image_path(right_dir, right[i].file);
    entry.partner_timestamp_us = right_ns / 1000U;
    const std::uint64_t difference =
        right_ns > timestamp_ns ? right_ns - timestamp_ns : timestamp_ns - right_ns;
    if (difference > kEurocPairToleranceNs) {
      entry.defect = kTimestampMismatch;
    }
    entry.timestamp_us = timestamp_ns / 1000U;
    if (!ground_truth.empty()) {
      entry.ground_truth = interpolate_ground_truth(ground_truth, timestamp_ns);
    }
  }
  sequence->format = PixelFormat::kStereoPlanar8;
  return first_image_size(path, *sequence, &sequence->width, &sequence->height);
}

Status read_raw_sequence(const std::string& path, double frame_rate_hz, Sequence* sequence) {
  const std::string info_path = path + "/raw_frames.yaml";
  int width = 0;
  int height = 0;
  std::string format_name;
  double rate = frame_rate_hz;
  try {
    YamlNode root;
    LCV_RETURN_IF_ERROR(parse_yaml_file(info_path, &root));
    const char* const size_keys[2] = {"width", "height"};
    int* const size_values[2] = {&width, &height};
    for (int k = 0; k < 2; ++k) {
      const YamlNode* node = root.find(size_keys[k]);
      if (node == nullptr || !node->is_integer()) {
        return Status::error(StatusCode::kParseError, "%s: key '%s': expected an integer",
                             info_path.c_str(), size_keys[k]);
      }
      if (node->integer() < 1 || node->integer() > 65535) {
        return Status::error(StatusCode::kOutOfRange, "%s: key '%s': %lld is not in [1, 65535]",
                             info_path.c_str(), size_keys[k],
                             static_cast<long long>(node->integer()));
      }
      *size_values[k] = static_cast<int>(node->integer());
    }
    const YamlNode* format_node = root.find("format");
    if (format_node == nullptr || !format_node->is_string()) {
      return Status::error(StatusCode::kParseError,
                           "%s: key 'format': expected \"stereo-interleaved-16\", "
                           "\"stereo-planar-8\" or \"grey-8\"",
                           info_path.c_str());
    }
    format_name = format_node->text();
    const YamlNode* rate_node = root.find("frame_rate_hz");
    if (rate_node != nullptr && !rate_node->is_null()) {
      if (!rate_node->is_number()) {
        return Status::error(StatusCode::kParseError, "%s: key 'frame_rate_hz': expected a number",
                             info_path.c_str());
      }
      rate = rate_node->real();
      // A camera between 0.1 Hz (a time-lapse) and 1000 Hz (beyond any stereo camera's
      // readout); outside, the value is a period or a typo, and frame times would be nonsense.
      if (!(rate >= 0.1 && rate <= 1000.0)) {
        return Status::error(StatusCode::kOutOfRange,
                             "%s: key 'frame_rate_hz': %g Hz is implausible (expected 0.1 to "
                             "1000 Hz; a period in seconds?)",
                             info_path.c_str(), rate);
      }
    }
  } catch (const std::exception& error) {
    return Status::error(StatusCode::kParseError, "%s: %s", info_path.c_str(), error.what());
  } catch (...) {
    return Status::error(StatusCode::kParseError, "%s: unreadable (unknown exception)",
                         info_path.c_str());
  }
  bool known = false;
  for (const PixelFormat format :
       {PixelFormat::kStereoInterleaved16, PixelFormat::kStereoPlanar8, PixelFormat::kGrey8}) {
    if (format_name == pixel_format_name(format)) {
      sequence->format = format;
      known = true;
    }
  }
  if (!known) {
    return Status::error(StatusCode::kParseError,
                         "%s: key 'format': \"%s\" is not \"stereo-interleaved-16\", "
                         "\"stereo-planar-8\" or \"grey-8\"",
                         info_path.c_str(), format_name.c_str());
  }
  sequence->width = static_cast<std::uint32_t>(width);
  sequence->height = static_cast<std::uint32_t>(height);

  const std::string times_path = path + "/times.txt";
  std::vector<std::uint64_t> times_us;
  std::size_t count = 0;
  if (is_regular_file(times_path)) {
    LCV_RETURN_IF_ERROR(read_times_file(times_path, &times_us));
    count = times_us.size();
  } else {
    LCV_RETURN_IF_ERROR(count_frames_from_files(path, ".raw", &count));
  }
  if (count == 0) {
    return Status::error(StatusCode::kNotFound,
                         "%s: empty raw sequence (no times.txt lines, no NNNNNN.raw files)",
                         path.c_str());
  }
  sequence->entries.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    ReplayCamera::Entry& entry = sequence->entries[i];
    entry.left_path = path + "/" + six_digit_name(i, ".raw");
    entry.timestamp_us = times_us.empty() ? index_time_us(i, rate) : times_us[i];
  }
  return Status();
}

}  // namespace lcv::port::replay_detail
