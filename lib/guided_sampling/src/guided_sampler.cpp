#include "lcv/guided_sampling/guided_sampler.hpp"

#include <algorithm>
#include <limits>
#include <new>
#include <utility>

namespace lcv {

namespace {

// The four neighbours (i +- 1, j +- 1) of neighbour sampling.
constexpr int kNeighbourOffsets[4][2] = {{1, 1}, {1, -1}, {-1, 1}, {-1, -1}};

std::uint32_t draw_below(Pcg32& random, std::size_t bound) noexcept {
  return random.uniform_below(static_cast<std::uint32_t>(bound));
}

}  // namespace

Status GuidedSampler::init(const GuidedSamplerOptions& options, CycleSolver* solver) {
  initialised_ = false;
  if (solver == nullptr) {
    return Status::error(StatusCode::kInvalidArgument, "GuidedSampler: a CycleSolver is required");
  }
  if (options.pairs_per_frame == 0 || options.candidates_per_frame == 0 || options.window == 0 ||
      options.probe_limit == 0) {
    return Status::error(StatusCode::kInvalidArgument,
                         "GuidedSampler: pairs_per_frame, candidates_per_frame, window and "
                         "probe_limit must be >= 1");
  }
  if (options.hypotheses.capacity > std::numeric_limits<std::uint32_t>::max() / 2) {
    return Status::error(StatusCode::kOutOfRange, "GuidedSampler: too many hypotheses (%zu)",
                         options.hypotheses.capacity);
  }
  const StrategyProbabilities& p = options.setting.probabilities;
  if (p.breadth_first < 0 || p.depth_first < 0 || p.trajectory < 0 || p.neighbour < 0 ||
      p.breadth_first + p.depth_first > 1.0 + 1e-9 || p.trajectory + p.neighbour > 1.0 + 1e-9) {
    return Status::error(StatusCode::kInvalidArgument,
                         "GuidedSampler: strategy probabilities must be >= 0 with P_BF + P_DF <= 1 "
                         "and P_TS + P_NS <= 1");
  }
  options_ = options;
  solver_ = solver;
  random_.seed(options.seed, 0x6c6376ULL);  // stream "lcv"
  LCV_RETURN_IF_ERROR(
      store_.init(options.constraint_capacity, options.verified_history, options.verifier_horizon));
  LCV_RETURN_IF_ERROR(trajectory_.init(options.frame_capacity));
  LCV_RETURN_IF_ERROR(pool_.init(options.hypotheses));
  LCV_RETURN_IF_ERROR(times_sampled_.init(options.hypotheses.capacity));
  LCV_RETURN_IF_ERROR(weights_.init(options.hypotheses.capacity));
  if (options.matched_log_capacity == 0 || options.matched_log_capacity > (std::size_t{1} << 40U)) {
    return Status::error(StatusCode::kInvalidArgument,
                         "GuidedSampler: matched_log_capacity %zu must be in [1, 2^40]",
                         options.matched_log_capacity);
  }
  std::size_t matched_storage = 1;
  while (matched_storage < options.matched_log_capacity) {
    matched_storage *= 2;
  }
  matched_log_.reset(new (std::nothrow) MatchedEntry[matched_storage]);
  probe_hits_.reset(new (std::nothrow)
                        ConstraintStore::ProbeHit[2 * (2 * options.candidates_per_frame + 1)]);
  if (!matched_log_ || !probe_hits_) {
    return Status::error(StatusCode::kCapacityExceeded, "GuidedSampler: out of memory");
  }
  matched_mask_ = matched_storage - 1;
  matched_capacity_ = options.matched_log_capacity;
  matched_next_ = 0;
  squared_threshold_ = options.consistency_threshold_m * options.consistency_threshold_m;
  const std::size_t record_capacity =
      std::max(options.pairs_per_frame, options.candidates_per_frame);
  records_.reset(new (std::nothrow) VerificationRecord[record_capacity]);
  frame_constraints_.reset(new (std::nothrow) ConstraintId[options.candidates_per_frame]);
  if (!records_ || !frame_constraints_) {
    return Status::error(StatusCode::kCapacityExceeded, "GuidedSampler: out of memory");
  }
  frame_constraint_count_ = 0;
  next_free_slot_ = 0;
  weight_cursor_slot_ = 0;
  window_has_best_ = false;
  report_ = StepReport();
  statistics_ = GuidedSamplerStatistics();
  initialised_ = true;
  return Status();
}

const StepReport& GuidedSampler::step(const SE2& odometry_motion,
                                      const RetrievalCandidate* candidates,
                                      std::size_t candidate_count, Verifier& verifier) noexcept {
  report_ = StepReport();
  report_.verifications = records_.get();
  if (!initialised_) {
    return report_;
  }
  const std::uint32_t frame = trajectory_.frame_count();
  report_.frame = frame;
  trajectory_.append(odometry_motion);
  if (options_.verifier_horizon > 0 && frame >= options_.verifier_horizon) {
    // Frames below first_held have left the verifier: their constraints leave the pool.
    const auto first_held = static_cast<std::uint32_t>(frame - options_.verifier_horizon + 1);
    std::size_t steps = 0;
    const std::size_t retired =
        store_.retire_matches_before(first_held, options_.horizon_retirements_per_frame, &steps);
    report_.horizon_steps = static_cast<std::uint32_t>(steps);
    report_.horizon_retired += static_cast<std::uint32_t>(retired);
    statistics_.horizon_retired += retired;
  }
  add_candidates(candidates, candidate_count);

  switch (options_.setting.scheme) {
    case SamplingScheme::kGuided:
      verify_guided(verifier);
      break;
    case SamplingScheme::kNewestFirst:
      verify_current_frame(verifier, pairs_this_frame(), DrawRule::kNewestFirst);
      break;
    case SamplingScheme::kExhaustive:
      verify_current_frame(verifier, options_.candidates_per_frame, DrawRule::kExhaustive);
      break;
  }

  update_weights();
  if ((frame + 1) % options_.window == 0) {
    build_window_hypothesis();
  }
  ++statistics_.frames;
  return report_;
}

bool GuidedSampler::is_trivial(std::uint32_t query, std::uint32_t match) const noexcept {
  if (match >= query || !trajectory_.contains(query) || !trajectory_.contains(match)) {
    return true;
  }
  return trajectory_.distance(query) - trajectory_.distance(match) < options_.minimum_travel_m;
}

void GuidedSampler::add_candidates(const RetrievalCandidate* candidates,
                                   std::size_t count) noexcept {
  frame_constraint_count_ = 0;
  const std::uint32_t frame = report_.frame;
  for (std::size_t n = 0; n < count; ++n) {
    const RetrievalCandidate& candidate = candidates[n];
    if (n >= options_.candidates_per_frame || is_trivial(frame, candidate.frame)) {
      ++report_.candidates_dropped;
      continue;
    }
    if (!within_horizon(candidate.frame)) {
      ++report_.candidates_dropped;
      ++statistics_.horizon_refused;
      continue;
    }
    const ConstraintStore::AddResult added =
        store_.add(frame, candidate.frame, candidate.score, ConstraintOrigin::kRetrieval);
    if (!added.added) {
      ++report_.candidates_dropped;
      continue;
    }
    ++report_.constraints_added;
    frame_constraints_[frame_constraint_count_++] = added.id;
    if (!window_has_best_ || candidate.score > window_best_score_) {
      window_has_best_ = true;
      window_best_score_ = candidate.score;
      window_best_query_ = frame;
      window_best_match_ = candidate.frame;
    }
  }
}

bool GuidedSampler::verify(ConstraintId id, DrawRule rule, std::uint32_t hypothesis,
                           Verifier& verifier) noexcept {
  const Constraint* constraint = store_.find(id);
  if (constraint == nullptr || constraint->state != ConstraintState::kUnverified) {
    return false;
  }
  if (!within_horizon(constraint->match)) {  // match < query: the query is held if it is
    store_.retire(id);
    ++report_.horizon_retired;
    ++statistics_.horizon_retired;
    ++statistics_.horizon_retired_at_draw;
    return false;
  }
  const std::uint64_t start = now_us();
  const VerificationResult result = verifier.verify(constraint->query, constraint->match);
  report_.verifier_us += now_us() - start;
  const bool matched = result.available && result.inliers >= options_.inlier_threshold;
  VerificationRecord& record = records_[report_.verification_count++];
  record.id = id;
  record.query = constraint->query;
  record.match = constraint->match;
  record.inliers = result.inliers;
  record.available = result.available;
  record.matched = matched;
  record.rule = rule;
  record.hypothesis = hypothesis;
  store_.record_verification(id, result.inliers, matched);
  if (hypothesis != VerificationRecord::kNoHypothesis) {
    times_sampled_.increment(hypothesis);
  }
  if (matched) {
    push_matched(constraint->query, constraint->match);
    ++statistics_.matched;
  }
  statistics_.unavailable_draws += result.available ? 0U : 1U;
  ++statistics_.verifications;
  ++statistics_.draws_by_rule[static_cast<int>(rule)];
  return true;
}

void GuidedSampler::push_matched(std::uint32_t query, std::uint32_t match) noexcept {
  MatchedEntry& entry = matched_log_[matched_next_ & matched_mask_];
  entry.query = query;
  entry.match = match;
  // A frame the trajectory no longer holds is never held again: its check fails on contains().
  const Eigen::Vector2d q =
      trajectory_.contains(query) ? trajectory_.pose(query).translation() : Eigen::Vector2d(0, 0);
  const Eigen::Vector2d m =
      trajectory_.contains(match) ? trajectory_.pose(match).translation() : Eigen::Vector2d(0, 0);
  entry.query_x = q.x();
  entry.query_y = q.y();
  entry.match_x = m.x();
  entry.match_y = m.y();
  ++matched_next_;
}

void GuidedSampler::verify_current_frame(Verifier& verifier, std::size_t limit,
                                         DrawRule rule) noexcept {
  // The current frame's constraints, best score first (insertion sort of at most N_t ids; equal
  // scores keep the retrieval order).
  ConstraintId* ids = frame_constraints_.get();
  for (std::size_t a = 1; a < frame_constraint_count_; ++a) {
    const ConstraintId id = ids[a];
    const float score = store_.find(id)->score;
    std::size_t b = a;
    while (b > 0 && store_.find(ids[b - 1])->score < score) {
      ids[b] = ids[b - 1];
      --b;
    }
    ids[b] = id;
  }
  for (std::size_t n = 0; n < frame_constraint_count_ && report_.verification_count < limit; ++n) {
    verify(ids[n], rule, VerificationRecord::kNoHypothesis, verifier);
  }
}

std::uint32_t GuidedSampler::draw_hypothesis() noexcept {
  const std::size_t count = times_sampled_.size();
  const StrategyProbabilities& p = options_.setting.probabilities;
  const double u = random_.uniform_real();
  if (u < p.breadth_first) {
    return times_sampled_.at(0);  // the least sampled so far
  }
  if (u < p.breadth_first + p.depth_first) {
    // Uniformly from the upper half by importance weight (ranks [count - ceil(count/2), count)).
    const std::size_t upper = (count + 1) / 2;
    return weights_.at(count - upper + draw_below(random_, upper));
  }
  return times_sampled_.at(draw_below(random_, count));
}

ConstraintId GuidedSampler::draw_uniform() noexcept {
  const std::size_t count = store_.unverified_count();
  if (count == 0) {
    return ConstraintStore::kNone;
  }
  const ConstraintId id = store_.select_unverified(draw_below(random_, count));
  store_.count_consideration(id);
  return id;
}

void GuidedSampler::prefetch_block(ConstraintId seed) const noexcept {
  const ConstraintId reach = options_.candidates_per_frame;
  store_.prefetch_block(seed - std::min(seed - store_.oldest_id(), reach),
                        std::min(store_.next_id(), seed + reach + 1));
}

void GuidedSampler::collect_block(ConstraintId seed, ProbeBlock* block) noexcept {
  const ConstraintId reach = options_.candidates_per_frame;
  const ConstraintId begin = seed - std::min(seed - store_.oldest_id(), reach);
  const ConstraintId end = std::min(store_.next_id(), seed + reach + 1);
  block->seed = seed;
  block->query = store_.query_of(seed);
  block->count = store_.collect_unverified(begin, end, block->query, block->hits);
  report_.constraints_scanned += static_cast<std::uint32_t>(end - begin);
  for (std::size_t n = 0; n < block->count; ++n) {
    trajectory_.prefetch(block->hits[n].match);
  }
}

ConstraintId GuidedSampler::draw_trajectory(std::uint32_t hypothesis,
                                            std::size_t probe_limit) noexcept {
  // Rejection sampling by blocks: a uniformly drawn unverified constraint, then every unverified
  // constraint of the same query frame around it in the ring (the N_t constraints of a frame are
  // stored together); one of the block's constraints consistent with the hypothesis is taken
  // uniformly (reservoir of one). Up to probe_limit blocks.
  //
  // Memory: a block reads the compact probe array (8 bytes per constraint, sequential) and the
  // unverified set, the odometry of its match frames and the hypothesis' corrections; p(query,
  // h) is computed once per block. The blocks are pipelined, so that their cache misses overlap
  // the work on the current block: while block n is examined, block n+1 has been collected
  // (its match frames' odometry prefetched) and block n+2's window is being fetched. This is
  // exact: a block either returns a constraint or consumed no random number (the reservoir draws
  // only for consistent constraints, and the first one is always taken) and changed nothing that
  // the next seed or block depends on, so the next seeds are the ones that copies of the
  // generator draw now; a copy is adopted when the current block finds nothing. Considerations
  // are counted only for the blocks actually examined. The decisions are the plain loop's.
  const std::size_t limit = probe_limit;
  const bool valid = pool_.valid(hypothesis);
  const std::size_t hit_room = 2 * options_.candidates_per_frame + 1;
  ProbeBlock current;
  ProbeBlock following;
  current.hits = probe_hits_.get();
  following.hits = probe_hits_.get() + hit_room;
  const ConstraintId first = draw_uniform();
  if (first == ConstraintStore::kNone) {
    return first;
  }
  // unverified_count() > 0 from here on, and nothing changes it until this draw returns.
  const std::size_t unverified = store_.unverified_count();
  collect_block(first, &current);
  Pcg32 after_next = random_;  // the generator after drawing the next seed
  ConstraintId next_seed = ConstraintStore::kNone;
  if (limit > 1) {
    next_seed = store_.select_unverified(draw_below(after_next, unverified));
    prefetch_block(next_seed);
  }
  for (std::size_t probe = 0; probe < limit; ++probe) {
    ++report_.blocks_probed;
    // Stage 1: the seed after next, from a copy of the generator; fetch its window.
    Pcg32 after_second = after_next;
    ConstraintId second_seed = ConstraintStore::kNone;
    if (probe + 2 < limit) {
      second_seed = store_.select_unverified(draw_below(after_second, unverified));
      prefetch_block(second_seed);
    }
    // Stage 2: collect the next block (its window was fetched one block ago).
    if (probe + 1 < limit) {
      collect_block(next_seed, &following);
    }
    // Stage 3: examine the current block.
    store_.count_considerations(current.hits, current.count, current.seed);
    report_.consistency_checks += static_cast<std::uint32_t>(current.count);
    if (valid && trajectory_.contains(current.query)) {
      const Eigen::Vector2d a = pool_.map_position(hypothesis, current.query,
                                                   trajectory_.pose(current.query).translation());
      ConstraintId chosen = ConstraintStore::kNone;
      std::uint32_t consistent = 0;
      for (std::size_t n = 0; n < current.count; ++n) {
        const std::uint32_t match = current.hits[n].match;
        if (!trajectory_.contains(match) || !within_horizon(match)) {
          continue;
        }
        const Eigen::Vector2d b =
            pool_.map_position(hypothesis, match, trajectory_.pose(match).translation());
        if (!((a - b).squaredNorm() < squared_threshold_)) {
          continue;
        }
        ++consistent;
        if (random_.uniform_below(consistent) == 0) {
          chosen = current.hits[n].id;
        }
      }
      if (chosen != ConstraintStore::kNone) {
        return chosen;
      }
    }
    // Nothing consistent (with an invalid hypothesis or a forgotten frame nothing can be): no
    // random number was used since the seed's, so the next seed is the next draw_uniform().
    if (probe + 1 < limit) {
      random_ = after_next;
      store_.count_consideration(next_seed);
      std::swap(current, following);
      after_next = after_second;
      next_seed = second_seed;
    }
  }
  return ConstraintStore::kNone;
}

bool GuidedSampler::has_consistent_unverified(std::uint32_t hypothesis) const noexcept {
  // What draw_trajectory() accepts, over every held constraint instead of probe blocks.
  for (ConstraintId id = store_.oldest_id(); id < store_.next_id(); ++id) {
    const Constraint* c = store_.find(id);
    if (c != nullptr && c->state == ConstraintState::kUnverified && within_horizon(c->match) &&
        pool_.consistent(hypothesis, c->query, c->match, trajectory_,
                         options_.consistency_threshold_m)) {
      return true;
    }
  }
  return false;
}

void GuidedSampler::audit_trajectory_fallback(std::uint32_t hypothesis, bool probed) noexcept {
  GuidedSamplerStatistics::FallbackAudit& audit = statistics_.fallback_audit;
  if (!pool_.valid(hypothesis)) {
    ++audit.invalid_hypothesis;
    return;
  }
  const bool found = has_consistent_unverified(hypothesis);
  ++(!found ? audit.none_consistent : probed ? audit.missed : audit.missed_no_blocks);
  const std::size_t period = std::max<std::size_t>(options_.audit_every_hypothesis_period, 1);
  if (found || (audit.none_consistent - 1) % period != 0) {
    return;
  }
  ++audit.checked_every_hypothesis;
  for (std::uint32_t slot = 0; slot < next_free_slot_; ++slot) {
    if (slot != hypothesis && pool_.valid(slot) && has_consistent_unverified(slot)) {
      return;
    }
  }
  ++audit.none_for_any_hypothesis;
}

ConstraintId GuidedSampler::draw_neighbour(std::uint32_t hypothesis,
                                           std::size_t probe_limit) noexcept {
  const std::size_t matched = store_.matched_count();
  if (matched == 0) {
    return ConstraintStore::kNone;
  }
  const std::uint32_t newest_frame = report_.frame;
  for (std::size_t probe = 0; probe < probe_limit; ++probe) {
    const ConstraintId seed_id = store_.select_matched(draw_below(random_, matched));
    const std::uint32_t seed_query = store_.query_of(seed_id);
    const std::uint32_t seed_match = store_.match_of(seed_id);
    ++report_.blocks_probed;
    ++report_.consistency_checks;
    if (!pool_.consistent(hypothesis, seed_query, seed_match, trajectory_,
                          options_.consistency_threshold_m)) {
      continue;
    }
    const std::uint32_t first = draw_below(random_, 4);
    for (std::uint32_t n = 0; n < 4; ++n) {
      const int* offset = kNeighbourOffsets[(first + n) % 4];
      const std::int64_t query = std::int64_t{seed_query} + offset[0];
      const std::int64_t match = std::int64_t{seed_match} + offset[1];
      if (match < 0 || query > newest_frame) {
        continue;
      }
      const auto q = static_cast<std::uint32_t>(query);
      const auto m = static_cast<std::uint32_t>(match);
      if (is_trivial(q, m) || !within_horizon(m) || store_.was_verified(q, m)) {
        continue;
      }
      const ConstraintId held = store_.find_pair(q, m);
      if (held != ConstraintStore::kNone) {
        if (store_.find(held)->state == ConstraintState::kUnverified) {
          return held;
        }
        continue;
      }
      const ConstraintStore::AddResult added = store_.add(q, m, 0.0F, ConstraintOrigin::kNeighbour);
      if (added.added) {
        return added.id;
      }
    }
  }
  return ConstraintStore::kNone;
}

void GuidedSampler::verify_guided(Verifier& verifier) noexcept {
  const StrategyProbabilities& p = options_.setting.probabilities;
  // A bounded number of attempts: each either verifies one constraint or finds nothing left.
  const std::size_t pairs = pairs_this_frame();
  const std::size_t attempts = 2 * pairs;
  // A uniform draw that met a constraint beyond the horizon (retired, no slot spent) is drawn
  // again uniformly, at most 2K times per frame. (TS and NS never return one.)
  std::size_t redraws = 0;
  // TS / NS probe blocks: 2K probe_limit for the frame, at most draw_probe_limit for one draw.
  const std::size_t frame_blocks = attempts * options_.probe_limit;
  const std::size_t draw_blocks =
      options_.draw_probe_limit > 0 ? options_.draw_probe_limit : frame_blocks;
  for (std::size_t attempt = 0; attempt < attempts && report_.verification_count < pairs;
       ++attempt) {
    const double u = random_.uniform_real();
    const bool trajectory_rule = u < p.trajectory;
    const bool neighbour_rule = !trajectory_rule && u < p.trajectory + p.neighbour;
    ConstraintId id = ConstraintStore::kNone;
    DrawRule rule = DrawRule::kUniform;
    std::uint32_t hypothesis = VerificationRecord::kNoHypothesis;
    if ((trajectory_rule || neighbour_rule) && times_sampled_.size() > 0) {
      hypothesis = draw_hypothesis();
      const std::size_t left =
          frame_blocks > report_.blocks_probed ? frame_blocks - report_.blocks_probed : 0;
      const std::size_t limit = std::min(draw_blocks, left);
      if (limit > 0) {
        id = trajectory_rule ? draw_trajectory(hypothesis, limit)
                             : draw_neighbour(hypothesis, limit);
      }
      rule = trajectory_rule ? DrawRule::kTrajectory : DrawRule::kNeighbour;
      (trajectory_rule ? statistics_.trajectory_draws : statistics_.neighbour_draws) += 1;
      if (id == ConstraintStore::kNone) {
        rule = DrawRule::kFallbackUniform;
        (trajectory_rule ? statistics_.trajectory_fallbacks : statistics_.neighbour_fallbacks) += 1;
        if (trajectory_rule && options_.audit_fallbacks) {
          audit_trajectory_fallback(hypothesis, limit > 0);
        }
      }
    }
    if (id == ConstraintStore::kNone) {
      id = draw_uniform();
    }
    if (id == ConstraintStore::kNone) {
      break;  // nothing unverified is left
    }
    std::uint32_t retired_before = report_.horizon_retired;
    while (!verify(id, rule, hypothesis, verifier) && report_.horizon_retired != retired_before &&
           redraws < attempts) {
      ++redraws;
      id = draw_uniform();
      if (id == ConstraintStore::kNone) {
        return;  // nothing unverified is left
      }
      retired_before = report_.horizon_retired;
    }
  }
}

void GuidedSampler::update_weights() noexcept {
  const std::size_t slots = next_free_slot_;
  // The budget left by this frame's draws (see GuidedSamplerOptions::weight_checks_per_block).
  const std::size_t yielded = options_.weight_checks_per_block * report_.blocks_probed;
  std::size_t budget =
      options_.weight_checks_per_frame > yielded ? options_.weight_checks_per_frame - yielded : 0;
  budget =
      std::max(budget, std::min(options_.weight_checks_minimum, options_.weight_checks_per_frame));
  const std::uint64_t log_begin = matched_oldest();
  const std::uint64_t log_end = matched_next_;
  std::uint64_t backlog = 0;
  for (std::size_t visited = 0; visited < slots; ++visited) {
    const std::uint32_t slot = weight_cursor_slot_;
    Hypothesis& hypothesis = pool_.at(slot);
    if (hypothesis.valid) {
      if (hypothesis.matched_cursor < log_begin) {
        statistics_.matched_log_lost += log_begin - hypothesis.matched_cursor;
        hypothesis.matched_cursor = log_begin;
      }
      while (hypothesis.matched_cursor < log_end && budget > 0) {
        // What pool_.consistent() computes, from the odometry positions kept in the log.
        const MatchedEntry& entry = matched_log_[hypothesis.matched_cursor & matched_mask_];
        if (trajectory_.contains(entry.query) && trajectory_.contains(entry.match)) {
          const Eigen::Vector2d a =
              pool_.map_position(slot, entry.query, Eigen::Vector2d(entry.query_x, entry.query_y));
          const Eigen::Vector2d b =
              pool_.map_position(slot, entry.match, Eigen::Vector2d(entry.match_x, entry.match_y));
          if ((a - b).squaredNorm() < squared_threshold_) {
            weights_.increment(slot);
          }
        }
        ++hypothesis.matched_cursor;
        --budget;
        ++statistics_.weight_checks;
        ++report_.weight_checks;
      }
      backlog += log_end - hypothesis.matched_cursor;
    }
    if (budget == 0) {
      break;  // continue from this slot next frame
    }
    weight_cursor_slot_ = static_cast<std::uint32_t>((slot + 1) % slots);
  }
  statistics_.weight_backlog = backlog;
}

void GuidedSampler::build_window_hypothesis() noexcept {
  if (!window_has_best_) {
    return;
  }
  window_has_best_ = false;
  std::uint32_t slot = 0;
  bool replacing = false;
  if (next_free_slot_ < pool_.capacity()) {
    slot = next_free_slot_;
  } else {
    // Replacement rule: the lowest importance weight; among equals, the oldest.
    const std::uint32_t lowest = weights_.key(weights_.at(0));
    slot = weights_.at(0);
    for (std::size_t rank = 1; rank < weights_.size(); ++rank) {
      const std::uint32_t candidate = weights_.at(rank);
      if (weights_.key(candidate) != lowest) {
        break;
      }
      if (pool_.at(candidate).created_frame < pool_.at(slot).created_frame) {
        slot = candidate;
      }
    }
    replacing = true;
  }
  const std::uint64_t start = now_us();
  const Status built = pool_.build(slot, window_best_query_, window_best_match_, report_.frame,
                                   trajectory_, *solver_);
  report_.solve_us += now_us() - start;
  if (replacing) {
    times_sampled_.remove(slot);
    weights_.remove(slot);
    ++statistics_.hypotheses_replaced;
  }
  if (!built.ok()) {
    ++statistics_.hypothesis_solve_failures;
    if (!replacing) {
      return;  // the free slot stays free
    }
    pool_.invalidate(slot);
    // A replaced slot whose new hypothesis failed is reused at the next window.
    times_sampled_.insert(slot, 0);
    weights_.insert(slot, 0);
    return;
  }
  pool_.at(slot).matched_cursor = matched_oldest();
  if (!replacing) {
    ++next_free_slot_;
  }
  times_sampled_.insert(slot, 0);
  weights_.insert(slot, 0);
  ++statistics_.hypotheses_built;
  report_.hypothesis_built = true;
  report_.hypothesis_slot = slot;
}

std::size_t GuidedSampler::storage_bytes() const noexcept {
  const std::size_t m = options_.hypotheses.capacity;
  return store_.storage_bytes() + trajectory_.storage_bytes() + pool_.storage_bytes() +
         2 * m * 3 * sizeof(std::uint32_t) + (matched_mask_ + 1) * sizeof(MatchedEntry) +
         2 * (2 * options_.candidates_per_frame + 1) * sizeof(ConstraintStore::ProbeHit) +
         std::max(options_.pairs_per_frame, options_.candidates_per_frame) *
             sizeof(VerificationRecord) +
         options_.candidates_per_frame * sizeof(ConstraintId);
}

}  // namespace lcv
