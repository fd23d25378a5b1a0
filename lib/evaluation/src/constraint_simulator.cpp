#include "lcv/evaluation/constraint_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "lcv/core/det_math.hpp"
#include "lcv/core/fixed_hash_map.hpp"

namespace lcv {

namespace {

constexpr std::int64_t kCellOffset = std::int64_t{1} << 20;

// Builds a compressed index frame -> cell: sorted distinct keys, offsets, frames per key.
void build_index(const std::vector<std::int64_t>& key_of_frame, std::vector<std::int64_t>* keys,
                 std::vector<std::size_t>* start, std::vector<std::uint32_t>* frames) {
  std::vector<std::pair<std::int64_t, std::uint32_t>> pairs;
  pairs.reserve(key_of_frame.size());
  for (std::size_t frame = 0; frame < key_of_frame.size(); ++frame) {
    if (key_of_frame[frame] >= 0) {
      pairs.emplace_back(key_of_frame[frame], static_cast<std::uint32_t>(frame));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  keys->clear();
  start->clear();
  frames->clear();
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (i == 0 || pairs[i].first != pairs[i - 1].first) {
      keys->push_back(pairs[i].first);
      start->push_back(i);
    }
    frames->push_back(pairs[i].second);
  }
  start->push_back(pairs.size());
}

// Frames of `key` in the index, as [begin, end) into `frames`.
std::pair<std::size_t, std::size_t> lookup(const std::vector<std::int64_t>& keys,
                                           const std::vector<std::size_t>& start,
                                           std::int64_t key) {
  const auto it = std::lower_bound(keys.begin(), keys.end(), key);
  if (it == keys.end() || *it != key) {
    return {0, 0};
  }
  const auto index = static_cast<std::size_t>(it - keys.begin());
  return {start[index], start[index + 1]};
}

double clamp01(double value) {
  return std::min(1.0, std::max(0.0, value));
}

constexpr double kPi = 3.14159265358979323846;
// Passes of consecutive frames whose ends lie this close continue each other (the closest frame
// moves by about one frame per frame; rank noise and gaps in the run move it further).
constexpr std::uint32_t kPassSlackFrames = 5;
constexpr std::size_t kPassReserve = 256;

}  // namespace

std::int64_t ConstraintSimulator::cell_key(double x, double y, double size) const noexcept {
  const auto ix = static_cast<std::int64_t>(std::floor(x / size)) + kCellOffset;
  const auto iy = static_cast<std::int64_t>(std::floor(y / size)) + kCellOffset;
  return (ix << 21) | iy;
}

Status ConstraintSimulator::init(const Route& route, const SimulatorOptions& options) {
  if (route.poses.size() < 2) {
    return Status::error(StatusCode::kInvalidArgument,
                         "simulator: the route has fewer than 2 poses");
  }
  if (options.candidates_per_frame == 0 || options.loop_distance_m <= 0.0) {
    return Status::error(StatusCode::kInvalidArgument,
                         "simulator: candidates_per_frame and loop_distance_m must be positive");
  }
  route_ = &route;
  options_ = options;
  distance_ = route.cumulative_distance();
  const std::size_t frames = route.poses.size();
  odometry_random_.seed(options.seed, 1);
  retrieval_random_.seed(options.seed, 2);

  // Spatial index of the truth at the loop distance.
  std::vector<std::int64_t> cell(frames);
  for (std::size_t f = 0; f < frames; ++f) {
    cell[f] = cell_key(route.poses[f].x(), route.poses[f].y(), options.loop_distance_m);
  }
  build_index(cell, &cell_keys_, &cell_start_, &cell_frames_);

  // Ground-truth loop partners.
  has_partner_.assign(frames, false);
  std::vector<std::uint32_t> partners;
  for (std::size_t f = 0; f < frames; ++f) {
    revisit_frames(static_cast<std::uint32_t>(f), &partners);
    has_partner_[f] = !partners.empty();
  }
  first_eligible_frame_ = static_cast<std::uint32_t>(
      std::lower_bound(distance_.begin(), distance_.end(), options.minimum_travel_m) -
      distance_.begin());

  // Look-alike places: a seeded fraction of the visited cells, paired up with each other.
  std::vector<std::int64_t> coarse(frames);
  for (std::size_t f = 0; f < frames; ++f) {
    coarse[f] = cell_key(route.poses[f].x(), route.poses[f].y(), options.lookalike_cell_m);
  }
  std::vector<std::int64_t> visited = coarse;
  std::sort(visited.begin(), visited.end());
  visited.erase(std::unique(visited.begin(), visited.end()), visited.end());
  std::vector<std::int64_t> chosen;
  for (const std::int64_t key : visited) {
    const double u =
        static_cast<double>(mix64(static_cast<std::uint64_t>(key) ^ options.seed) >> 11U) /
        9007199254740992.0;
    if (u < options.lookalike_fraction) {
      chosen.push_back(key);
    }
  }
  Pcg32 pairing(options.seed, 3);
  for (std::size_t i = chosen.size(); i > 1; --i) {  // Fisher-Yates
    std::swap(chosen[i - 1], chosen[pairing.uniform_below(static_cast<std::uint32_t>(i))]);
  }
  if (chosen.size() % 2 == 1) {
    chosen.pop_back();
  }
  twins_.clear();
  for (std::size_t i = 0; i + 1 < chosen.size(); i += 2) {
    twins_.emplace_back(chosen[i], chosen[i + 1]);
    twins_.emplace_back(chosen[i + 1], chosen[i]);
  }
  std::sort(twins_.begin(), twins_.end());
  lookalike_cell_.assign(frames, -1);
  for (std::size_t f = 0; f < frames; ++f) {
    if (twin_of(coarse[f]) >= 0) {
      lookalike_cell_[f] = coarse[f];
    }
  }
  build_index(lookalike_cell_, &lookalike_keys_, &lookalike_start_, &lookalike_frames_);
  scratch_frames_.reserve(1024);
  latest_frame_ = 0;

  // The correlated-misses chain: P(hit | miss) = 1 / mean miss run, P(miss | hit) from the
  // stationary probability p = P(hit | miss) / (P(hit | miss) + P(miss | hit)).
  const double p = options.revisit_detection_probability;
  if (options.correlated_misses) {
    if (options.revisit_miss_run_frames < 1.0) {
      return Status::error(StatusCode::kInvalidArgument,
                           "simulator: revisit_miss_run_frames must be at least 1");
    }
    hit_after_miss_ = 1.0 / options.revisit_miss_run_frames;
    const double miss_after_hit = p > 0.0 ? hit_after_miss_ * (1.0 - p) / p : 1.0;
    if (p > 0.0 && miss_after_hit > 1.0) {
      return Status::error(StatusCode::kInvalidArgument,
                           "simulator: revisit_miss_run_frames is too short for "
                           "revisit_detection_probability (runs of hits would last under a frame)");
    }
    hit_after_hit_ = 1.0 - miss_after_hit;
    if (p <= 0.0) {
      hit_after_miss_ = 0.0;
    }
  }
  if (options.view_direction && !(options.view_full_overlap_deg >= 0.0 &&
                                  options.view_no_overlap_deg > options.view_full_overlap_deg &&
                                  options.view_no_overlap_deg <= 180.0)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "simulator: need 0 <= view_full_overlap_deg < view_no_overlap_deg <= 180");
  }
  passes_.clear();
  previous_passes_.clear();
  passes_.reserve(kPassReserve);
  previous_passes_.reserve(kPassReserve);
  passes_frame_ = 0;
  return Status();
}

std::int64_t ConstraintSimulator::twin_of(std::int64_t lookalike_cell) const noexcept {
  const auto it = std::lower_bound(twins_.begin(), twins_.end(),
                                   std::make_pair(lookalike_cell, std::int64_t{-1}));
  return it != twins_.end() && it->first == lookalike_cell ? it->second : -1;
}

void ConstraintSimulator::revisit_frames(std::uint32_t frame,
                                         std::vector<std::uint32_t>* out) const {
  out->clear();
  const SE2& pose = route_->poses[frame];
  const double size = options_.loop_distance_m;
  const auto ix = static_cast<std::int64_t>(std::floor(pose.x() / size)) + kCellOffset;
  const auto iy = static_cast<std::int64_t>(std::floor(pose.y() / size)) + kCellOffset;
  for (std::int64_t dx = -1; dx <= 1; ++dx) {
    for (std::int64_t dy = -1; dy <= 1; ++dy) {
      const auto range = lookup(cell_keys_, cell_start_, ((ix + dx) << 21) | (iy + dy));
      for (std::size_t i = range.first; i < range.second; ++i) {
        const std::uint32_t other = cell_frames_[i];
        if (other < frame && distance_[frame] - distance_[other] >= options_.minimum_travel_m &&
            true_distance(frame, other) < options_.loop_distance_m) {
          out->push_back(other);
        }
      }
    }
  }
  std::sort(out->begin(), out->end());
}

double ConstraintSimulator::true_distance(std::uint32_t a, std::uint32_t b) const noexcept {
  return (route_->poses[a].translation() - route_->poses[b].translation()).norm();
}

double ConstraintSimulator::view_overlap(std::uint32_t a, std::uint32_t b) const noexcept {
  if (!options_.view_direction || a >= route_->poses.size() || b >= route_->poses.size()) {
    return 1.0;
  }
  // Heading difference in [0, pi]; plain arithmetic (no libm), the same on every target.
  double difference = route_->poses[a].angle() - route_->poses[b].angle();
  while (difference > kPi) {
    difference -= 2.0 * kPi;
  }
  while (difference < -kPi) {
    difference += 2.0 * kPi;
  }
  const double degrees = std::fabs(difference) * (180.0 / kPi);
  if (degrees <= options_.view_full_overlap_deg) {
    return 1.0;
  }
  if (degrees >= options_.view_no_overlap_deg) {
    return 0.0;
  }
  return (options_.view_no_overlap_deg - degrees) /
         (options_.view_no_overlap_deg - options_.view_full_overlap_deg);
}

bool ConstraintSimulator::pass_retrievable(std::uint32_t first, std::uint32_t last) noexcept {
  const Pass* before = nullptr;
  for (const Pass& pass : previous_passes_) {
    if (pass.first <= last + kPassSlackFrames && first <= pass.last + kPassSlackFrames) {
      before = &pass;
      break;
    }
  }
  const double p = before == nullptr     ? options_.revisit_detection_probability
                   : before->retrievable ? hit_after_hit_
                                         : hit_after_miss_;
  const bool retrievable = retrieval_random_.bernoulli(p);
  if (passes_.size() < passes_.capacity()) {  // never reallocates: a pass beyond is a new one
    passes_.push_back({first, last, retrievable});
  }
  return retrievable;
}

double ConstraintSimulator::false_inliers(Pcg32* random) const noexcept {
  const double u = random->uniform_real();  // one draw either way: the sequence is the same
  if (options_.measured_false_inliers) {
    const auto index = std::min<std::size_t>(100, static_cast<std::size_t>(u * 101.0));
    return kMeasuredFalseInlierPercentiles[index];
  }
  return -options_.false_inliers_mean * det::log(1.0 - u);
}

bool ConstraintSimulator::is_loop(std::uint32_t a, std::uint32_t b) const noexcept {
  return a < route_->poses.size() && b < route_->poses.size() &&
         true_distance(a, b) < options_.loop_distance_m;
}

bool ConstraintSimulator::is_lookalike(std::uint32_t a, std::uint32_t b) const noexcept {
  if (a >= lookalike_cell_.size() || b >= lookalike_cell_.size() || lookalike_cell_[a] < 0) {
    return false;
  }
  return twin_of(lookalike_cell_[a]) == lookalike_cell_[b];
}

SE2 ConstraintSimulator::odometry(std::uint32_t frame) noexcept {
  latest_frame_ = std::max(latest_frame_, frame);
  if (frame == 0 || frame >= route_->poses.size()) {
    return SE2();
  }
  const SE2 truth = route_->poses[frame - 1].between(route_->poses[frame]);
  const double metres = truth.translation().norm();
  const double scale = (1.0 + options_.odometry_scale_bias) *
                       (1.0 + options_.odometry_translation_sigma * odometry_random_.normal());
  const double yaw_error =
      options_.odometry_heading_bias_per_metre * metres +
      options_.odometry_heading_sigma_per_metre * std::sqrt(metres) * odometry_random_.normal();
  return SE2(truth.translation() * scale, truth.angle() + yaw_error);
}

void ConstraintSimulator::candidates(std::uint32_t frame, std::vector<RetrievalCandidate>* out) {
  out->clear();
  latest_frame_ = std::max(latest_frame_, frame);
  if (frame != passes_frame_ || frame == 0) {  // a new frame: its passes follow the last frame's
    previous_passes_.swap(passes_);
    if (frame != passes_frame_ + 1) {
      previous_passes_.clear();  // not the next frame: no pass continues
    }
    passes_.clear();
    passes_frame_ = frame;
  }
  if (frame >= route_->poses.size() || frame <= first_eligible_frame_) {
    return;
  }
  // Last frame with minimum_travel_m of travel before `frame`: distractors come from [0, last].
  const double limit = distance_[frame] - options_.minimum_travel_m;
  const auto last = static_cast<std::uint32_t>(
      std::upper_bound(distance_.begin(), distance_.end(), limit) - distance_.begin());
  if (last == 0) {
    return;
  }
  auto add = [&](std::uint32_t other, double score) {
    if (out->size() >= options_.candidates_per_frame) {
      return;
    }
    for (const RetrievalCandidate& held : *out) {
      if (held.frame == other) {
        return;
      }
    }
    out->push_back({other, static_cast<float>(clamp01(score))});
  };
  // True revisits: one detection per pass (a run of consecutive frames).
  revisit_frames(frame, &scratch_frames_);
  std::size_t begin = 0;
  while (begin < scratch_frames_.size()) {
    std::size_t end = begin + 1;
    while (end < scratch_frames_.size() && scratch_frames_[end] == scratch_frames_[end - 1] + 1) {
      ++end;
    }
    std::uint32_t closest = scratch_frames_[begin];
    for (std::size_t i = begin; i < end; ++i) {
      if (true_distance(frame, scratch_frames_[i]) < true_distance(frame, closest)) {
        closest = scratch_frames_[i];
      }
    }
    bool detected = options_.correlated_misses
                        ? pass_retrievable(scratch_frames_[begin], scratch_frames_[end - 1])
                        : retrieval_random_.bernoulli(options_.revisit_detection_probability);
    if (detected && options_.view_direction) {
      const double floor = options_.view_retrieval_floor;
      const double retrieved = floor + (1.0 - floor) * view_overlap(frame, closest);
      detected = retrieved >= 1.0 || retrieval_random_.bernoulli(retrieved);
    }
    if (detected) {
      for (std::size_t n = 0; n < options_.revisit_frames; ++n) {
        const double offset = std::round(options_.rank_noise_frames * retrieval_random_.normal());
        const double proposed = std::min(static_cast<double>(last - 1),
                                         std::max(0.0, static_cast<double>(closest) + offset));
        add(static_cast<std::uint32_t>(proposed),
            options_.true_score_mean + options_.true_score_sigma * retrieval_random_.normal());
      }
    }
    begin = end;
  }
  // Look-alike places: frames of the twin cell.
  if (lookalike_cell_[frame] >= 0 &&
      retrieval_random_.bernoulli(options_.lookalike_proposal_probability)) {
    const auto range = lookup(lookalike_keys_, lookalike_start_, twin_of(lookalike_cell_[frame]));
    std::size_t eligible = 0;
    while (range.first + eligible < range.second &&
           lookalike_frames_[range.first + eligible] < last) {
      ++eligible;
    }
    if (eligible > 0) {
      for (int n = 0; n < 2; ++n) {
        const std::uint32_t other =
            lookalike_frames_[range.first + retrieval_random_.uniform_below(
                                                static_cast<std::uint32_t>(eligible))];
        add(other,
            options_.lookalike_score_mean + options_.true_score_sigma * retrieval_random_.normal());
      }
    }
  }
  // Distractors.
  while (out->size() < options_.candidates_per_frame && out->size() < last) {
    // Two draws, sequenced: as two arguments of one call their order was unspecified, and GCC
    // evaluates them right to left on x86-64 but left to right on aarch64 (docs/determinism.md).
    // The score first keeps x86-64's results.
    const double score = options_.distractor_score_mean +
                         options_.distractor_score_sigma * retrieval_random_.normal();
    const std::uint32_t other = retrieval_random_.uniform_below(last);
    add(other, score);
  }
  std::stable_sort(
      out->begin(), out->end(),
      [](const RetrievalCandidate& a, const RetrievalCandidate& b) { return a.score > b.score; });
}

VerificationResult ConstraintSimulator::verify(FrameIndex query, FrameIndex match) noexcept {
  VerificationResult result;
  if (query >= route_->poses.size() || match >= route_->poses.size()) {
    return result;
  }
  const std::size_t held = options_.frame_store_capacity;
  if (held > 0 && (std::min(query, match) + held <= latest_frame_)) {
    return result;  // the frame store no longer holds the older frame
  }
  const auto a = static_cast<std::uint32_t>(query);
  const auto b = static_cast<std::uint32_t>(match);
  // Deterministic per pair: the draws come from a generator seeded by the pair.
  Pcg32 random(mix64(options_.seed ^ mix64((std::uint64_t{a} << 32U) | b)), 4);
  double inliers = 0.0;
  const double false_count = false_inliers(&random);
  if (is_loop(a, b)) {
    if (random.bernoulli(options_.true_failure_probability)) {
      inliers = false_count;
    } else if (options_.view_direction && random.uniform_real() >= view_overlap(a, b)) {
      inliers = false_count;  // the views do not overlap: a different place to the verifier
    } else {
      inliers = options_.true_inliers *
                det::exp(-true_distance(a, b) / options_.true_inliers_decay_m) *
                det::exp(0.3 * random.normal());
    }
  } else if (is_lookalike(a, b)) {
    inliers = options_.lookalike_inliers_mean + options_.lookalike_inliers_sigma * random.normal();
  } else {
    inliers = false_count;
  }
  result.available = true;
  result.inliers = static_cast<std::uint32_t>(std::max(0.0, std::floor(inliers)));
  result.matches = result.inliers + 40;
  return result;
}

}  // namespace lcv

namespace lcv {

void declare_simulator_config(ConfigSchema* schema, SimulatorOptions* o) {
  const SimulatorOptions d;
  auto real = [&](const char* key, double* target, double value, double lo, double hi,
                  const char* text) {
    schema->add_real(std::string("simulator.") + key, target, value, lo, hi, text);
  };
  real("loop_distance_m", &o->loop_distance_m, d.loop_distance_m, 0.1, 1e4,
       "ground truth: frames closer than this are the same place (m)");
  real("minimum_travel_m", &o->minimum_travel_m, d.minimum_travel_m, 0.0, 1e7,
       "pairs with less travel between them are trivial (m)");
  schema->add_integer<std::size_t>("simulator.candidates_per_frame", &o->candidates_per_frame,
                                   d.candidates_per_frame, 1, 1000, "N_t retrieval candidates");
  real("odometry_scale_bias", &o->odometry_scale_bias, d.odometry_scale_bias, -0.5, 0.5,
       "odometry scale error (fraction)");
  real("odometry_translation_sigma", &o->odometry_translation_sigma, d.odometry_translation_sigma,
       0.0, 1.0, "per-frame translation noise (fraction)");
  real("odometry_heading_bias_per_metre", &o->odometry_heading_bias_per_metre,
       d.odometry_heading_bias_per_metre, -1.0, 1.0, "yaw bias (rad/m)");
  real("odometry_heading_sigma_per_metre", &o->odometry_heading_sigma_per_metre,
       d.odometry_heading_sigma_per_metre, 0.0, 1.0, "yaw random walk (rad/sqrt(m))");
  real("revisit_detection_probability", &o->revisit_detection_probability,
       d.revisit_detection_probability, 0.0, 1.0,
       "a true earlier pass in the same direction appears among candidates");
  schema->add_integer<std::size_t>("simulator.revisit_frames", &o->revisit_frames, d.revisit_frames,
                                   1, 50, "frames proposed per detected pass");
  real("rank_noise_frames", &o->rank_noise_frames, d.rank_noise_frames, 0.0, 1000.0,
       "sigma of the proposed frame around the closest one");
  real("true_score_mean", &o->true_score_mean, d.true_score_mean, 0.0, 1.0,
       "score of true revisits");
  real("true_score_sigma", &o->true_score_sigma, d.true_score_sigma, 0.0, 1.0, "score spread");
  real("lookalike_cell_m", &o->lookalike_cell_m, d.lookalike_cell_m, 1.0, 1e4,
       "size of a look-alike place (m)");
  real("lookalike_fraction", &o->lookalike_fraction, d.lookalike_fraction, 0.0, 1.0,
       "fraction of places that have a look-alike twin");
  real("lookalike_proposal_probability", &o->lookalike_proposal_probability,
       d.lookalike_proposal_probability, 0.0, 1.0, "a twin's frames appear among candidates");
  real("lookalike_score_mean", &o->lookalike_score_mean, d.lookalike_score_mean, 0.0, 1.0,
       "score of look-alike candidates");
  real("distractor_score_mean", &o->distractor_score_mean, d.distractor_score_mean, 0.0, 1.0,
       "score of distractors");
  real("distractor_score_sigma", &o->distractor_score_sigma, d.distractor_score_sigma, 0.0, 1.0,
       "distractor score spread");
  real("true_inliers", &o->true_inliers, d.true_inliers, 0.0, 1e5,
       "inliers of a true pair at zero distance (EuRoC pair: 127)");
  real("true_inliers_decay_m", &o->true_inliers_decay_m, d.true_inliers_decay_m, 0.01, 1e4,
       "inliers fall as exp(-distance / this)");
  real("true_failure_probability", &o->true_failure_probability, d.true_failure_probability, 0.0,
       1.0, "a true pair fails verification");
  real("false_inliers_mean", &o->false_inliers_mean, d.false_inliers_mean, 0.0, 1e4,
       "mean inliers of a different-place pair (exponential)");
  real("lookalike_inliers_mean", &o->lookalike_inliers_mean, d.lookalike_inliers_mean, 0.0, 1e4,
       "mean inliers of a look-alike pair");
  real("lookalike_inliers_sigma", &o->lookalike_inliers_sigma, d.lookalike_inliers_sigma, 0.0, 1e4,
       "spread of look-alike inliers");
  schema->add_bool("simulator.correlated_misses", &o->correlated_misses, d.correlated_misses,
                   "retrieval misses come in runs along a revisit (two-state Markov chain)");
  real("revisit_miss_run_frames", &o->revisit_miss_run_frames, d.revisit_miss_run_frames, 1.0, 1e6,
       "mean length of a run of retrieval misses (frames)");
  schema->add_bool("simulator.view_direction", &o->view_direction, d.view_direction,
                   "retrieval and true-pair verification fade with the heading difference");
  real("view_full_overlap_deg", &o->view_full_overlap_deg, d.view_full_overlap_deg, 0.0, 180.0,
       "heading difference up to which views overlap fully (deg)");
  real("view_no_overlap_deg", &o->view_no_overlap_deg, d.view_no_overlap_deg, 0.0, 180.0,
       "heading difference from which views do not overlap (deg)");
  real("view_retrieval_floor", &o->view_retrieval_floor, d.view_retrieval_floor, 0.0, 1.0,
       "retrieval probability factor of a revisit whose views do not overlap");
  schema->add_bool("simulator.measured_false_inliers", &o->measured_false_inliers,
                   d.measured_false_inliers,
                   "different-place inliers from the percentiles measured on real pairs");
  schema->add_integer<std::size_t>("frame_store.capacity", &o->frame_store_capacity,
                                   d.frame_store_capacity, 0, 100000000,
                                   "frames the verifier holds, as the pipeline's key (0 = all)");
  schema->add_integer<std::uint64_t>("simulator.seed", &o->seed, d.seed, 0, std::uint64_t{1} << 53U,
                                     "seed of the simulator");
}

}  // namespace lcv
