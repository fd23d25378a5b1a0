#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "allocation_guard.hpp"
#include "lcv/guided_sampling/guided_sampler.hpp"
#include "test_support.hpp"

namespace {

using lcv::test::SquareWorld;

lcv::GuidedSamplerOptions small_options(int setting_number) {
  lcv::GuidedSamplerOptions options;
  options.setting = *lcv::paper_setting(setting_number);
  options.pairs_per_frame = 5;
  options.constraint_capacity = 20000;
  options.verified_history = 20000;
  options.frame_capacity = 4000;
  options.hypotheses.capacity = 100;
  options.hypotheses.cycle_nodes = 16;
  options.matched_log_capacity = 1024;
  options.seed = 7;
  return options;
}

// Runs `frames` frames of the square world; calls `check` after every step.
template <typename Check>
void run(lcv::GuidedSampler& sampler, std::uint32_t frames, Check check) {
  lcv::test::FunctionVerifier verifier(lcv::test::square_world_inliers);
  lcv::Pcg32 retrieval(99, 1);
  std::vector<lcv::RetrievalCandidate> candidates;
  candidates.reserve(64);
  for (std::uint32_t frame = 0; frame < frames; ++frame) {
    const std::size_t count = SquareWorld::candidates(frame, retrieval, &candidates);
    const lcv::StepReport& report =
        sampler.step(SquareWorld::motion(frame), candidates.data(), count, verifier);
    check(report);
  }
}

}  // namespace

TEST(GuidedSampler, VerifiesExactlyKPerFrameUnlessNothingIsLeft) {
  for (const int setting : {1, 2, 3, 7, 11, 13}) {
    lcv::test::LinearCycleSolver solver;
    lcv::GuidedSampler sampler;
    ASSERT_TRUE(sampler.init(small_options(setting), &solver).ok());
    std::uint64_t short_frames = 0;
    run(sampler, 1200, [&](const lcv::StepReport& report) {
      ASSERT_LE(report.verification_count, 5U);
      if (report.verification_count < 5) {
        // Fewer than K only when no unverified constraint is left.
        ASSERT_EQ(sampler.constraints().unverified_count(), 0U) << "frame " << report.frame;
        ++short_frames;
      }
      for (std::size_t n = 0; n < report.verification_count; ++n) {
        const lcv::VerificationRecord& record = report.verifications[n];
        ASSERT_GT(record.query, record.match);
        ASSERT_EQ(record.matched, record.inliers >= 8U);
      }
    });
    // Frames 0..99 have no candidates; the next few have only frame 0 to propose.
    EXPECT_GE(short_frames, 100U) << "setting " << setting;
    EXPECT_LE(short_frames, 105U) << "setting " << setting;
    EXPECT_GE(sampler.statistics().verifications, 5U * 1095U) << "setting " << setting;
    EXPECT_GT(sampler.statistics().hypotheses_built, 100U);
  }
}

TEST(GuidedSampler, NeverVerifiesAPairTwice) {
  lcv::test::LinearCycleSolver solver;
  lcv::GuidedSampler sampler;
  ASSERT_TRUE(sampler.init(small_options(4), &solver).ok());  // NS + TS
  std::vector<std::uint64_t> pairs;
  run(sampler, 1000, [&](const lcv::StepReport& report) {
    for (std::size_t n = 0; n < report.verification_count; ++n) {
      pairs.push_back((std::uint64_t{report.verifications[n].query} << 32U) |
                      report.verifications[n].match);
    }
  });
  std::sort(pairs.begin(), pairs.end());
  EXPECT_EQ(std::adjacent_find(pairs.begin(), pairs.end()), pairs.end());
  EXPECT_GT(sampler.statistics().draws_by_rule[static_cast<int>(lcv::DrawRule::kNeighbour)], 0U);
}

TEST(GuidedSampler, SameSeedSameDecisionsOtherSeedOthers) {
  std::vector<std::uint64_t> first;
  std::vector<std::uint64_t> second;
  std::vector<std::uint64_t> other;
  for (int run_index = 0; run_index < 3; ++run_index) {
    lcv::test::LinearCycleSolver solver;
    lcv::GuidedSampler sampler;
    lcv::GuidedSamplerOptions options = small_options(13);
    options.seed = run_index == 2 ? 8 : 7;
    ASSERT_TRUE(sampler.init(options, &solver).ok());
    std::vector<std::uint64_t>& out = run_index == 0 ? first : run_index == 1 ? second : other;
    run(sampler, 600, [&](const lcv::StepReport& report) {
      for (std::size_t n = 0; n < report.verification_count; ++n) {
        out.push_back(report.verifications[n].id);
      }
    });
  }
  EXPECT_EQ(first, second);
  EXPECT_NE(first, other);
}

TEST(GuidedSampler, StepsAllocateNothingWithEveryRingWrapped) {
  lcv::test::LinearCycleSolver solver;
  lcv::GuidedSampler sampler;
  lcv::GuidedSamplerOptions options = small_options(13);
  options.constraint_capacity = 3000;  // 60 frames of candidates
  options.verified_history = 2000;
  options.frame_capacity = 1500;
  options.hypotheses.capacity = 40;
  options.matched_log_capacity = 64;
  options.weight_checks_per_frame = 200;
  ASSERT_TRUE(sampler.init(options, &solver).ok());
  lcv::test::FunctionVerifier verifier(lcv::test::square_world_inliers);
  lcv::Pcg32 retrieval(5, 5);
  std::vector<lcv::RetrievalCandidate> candidates;
  candidates.reserve(64);
  std::uint64_t allocations = 0;
  for (std::uint32_t frame = 0; frame < 5000; ++frame) {
    const std::size_t count = SquareWorld::candidates(frame, retrieval, &candidates);
    lcv::test::AllocationGuard guard;
    const lcv::StepReport& report =
        sampler.step(SquareWorld::motion(frame), candidates.data(), count, verifier);
    allocations += guard.allocations();
    ASSERT_EQ(report.frame, frame);
  }
  EXPECT_EQ(allocations, 0U);
  // Every ring wrapped: constraints, verified history, trajectory, hypotheses, matched log.
  EXPECT_GT(sampler.constraints().overwritten_count(), 100000U);
  EXPECT_GT(sampler.statistics().verifications, 2000U);
  EXPECT_FALSE(sampler.trajectory().contains(0));
  EXPECT_GT(sampler.statistics().hypotheses_replaced, 0U);
  EXPECT_GT(sampler.statistics().matched, 64U);
}

TEST(GuidedSampler, PerFrameWorkIsBoundedByTheConfiguration) {
  // The work counters of StepReport never exceed the configuration's bounds, whatever the length
  // of the run: 2K draws of at most probe_limit probes (plus one block looked ahead per draw),
  // blocks of at most 2 N_t + 1 constraints, weight_checks_per_frame weight checks less
  // weight_checks_per_block per block probed (at least weight_checks_minimum).
  for (const int setting : {7, 12}) {
    lcv::test::LinearCycleSolver solver;
    lcv::GuidedSampler sampler;
    lcv::GuidedSamplerOptions options = small_options(setting);
    options.probe_limit = 8;
    options.weight_checks_per_frame = 300;
    options.weight_checks_per_block = 10;
    options.weight_checks_minimum = 40;
    ASSERT_TRUE(sampler.init(options, &solver).ok());
    std::uint64_t weight_checks = 0;
    std::uint32_t frames_yielding = 0;  // frames whose draws' blocks cut the weight budget
    std::uint32_t most_blocks = 0;
    std::uint32_t most_weight_checks = 0;
    run(sampler, 2500, [&](const lcv::StepReport& report) {
      ASSERT_LE(report.blocks_probed, 2 * options.pairs_per_frame * options.probe_limit);
      // Each TS draw collects at most one block ahead that it does not examine.
      ASSERT_LE(report.constraints_scanned, (report.blocks_probed + 2 * options.pairs_per_frame) *
                                                (2 * options.candidates_per_frame + 1));
      ASSERT_LE(report.consistency_checks, report.constraints_scanned + report.blocks_probed);
      ASSERT_LE(report.weight_checks, options.weight_checks_per_frame);
      const std::size_t yielded = options.weight_checks_per_block * report.blocks_probed;
      const std::size_t budget = std::max<std::size_t>(
          options.weight_checks_minimum, yielded < options.weight_checks_per_frame
                                             ? options.weight_checks_per_frame - yielded
                                             : 0);
      ASSERT_LE(report.weight_checks, budget);
      frames_yielding +=
          report.weight_checks == budget && budget < options.weight_checks_per_frame ? 1U : 0U;
      weight_checks += report.weight_checks;
      most_blocks = std::max(most_blocks, report.blocks_probed);
      most_weight_checks = std::max(most_weight_checks, report.weight_checks);
    });
    EXPECT_EQ(weight_checks, sampler.statistics().weight_checks);
    EXPECT_GT(most_blocks, 0U);  // the counters count
    EXPECT_GT(most_weight_checks, options.weight_checks_minimum);
    // The budget was reached, and it was the one the draws' blocks cut.
    EXPECT_GT(frames_yielding, 0U);
  }
}

TEST(GuidedSampler, ADrawMayUseTheBlocksItsFrameLeftWithinTheFramesBound) {
  // draw_probe_limit 0 (the default): one TS draw may probe more than probe_limit blocks when the
  // frame's other draws left them; the frame stays within 2K probe_limit. draw_probe_limit =
  // probe_limit: every draw within probe_limit, as before issue 14.
  for (const std::size_t draw_limit : {std::size_t{0}, std::size_t{8}}) {
    SCOPED_TRACE(draw_limit);
    lcv::test::LinearCycleSolver solver;
    lcv::GuidedSampler sampler;
    lcv::GuidedSamplerOptions options = small_options(7);  // BF, TS alone
    options.probe_limit = 8;
    options.draw_probe_limit = draw_limit;
    ASSERT_TRUE(sampler.init(options, &solver).ok());
    std::uint64_t draws_before = 0;
    std::uint32_t frames_beyond = 0;  // a draw of the frame used more than probe_limit blocks
    run(sampler, 2500, [&](const lcv::StepReport& report) {
      const std::uint64_t draws = sampler.statistics().trajectory_draws - draws_before;
      draws_before = sampler.statistics().trajectory_draws;
      ASSERT_LE(report.blocks_probed, 2 * options.pairs_per_frame * options.probe_limit);
      // Each draw reads at most one block beyond those it probes (the pipelined look-ahead),
      // the bound lib/pipeline/work_counters.cpp gives constraints_scanned.
      ASSERT_LE(report.constraints_scanned,
                (report.blocks_probed + draws) * (2 * options.candidates_per_frame + 1));
      if (report.blocks_probed > draws * options.probe_limit) {
        ++frames_beyond;
      }
    });
    if (draw_limit == 0) {
      EXPECT_GT(frames_beyond, 0U);
    } else {
      EXPECT_EQ(frames_beyond, 0U);
    }
    EXPECT_GT(sampler.statistics().trajectory_draws, 1000U);
  }
}

TEST(GuidedSampler, TheFallbackAuditClassifiesEveryTsFallbackAndChangesNoDecision) {
  // audit_fallbacks (lcv_eval --audit-fallbacks) scans the store at each TS fallback. It must
  // not change a decision, and its classes must add up to the fallbacks. With one probe block a
  // draw, draws miss consistent constraints that exist; with many blocks, (almost) every
  // fallback is a hypothesis with nothing consistent left.
  struct Run {
    std::vector<std::uint64_t> decisions;
    lcv::GuidedSamplerStatistics statistics;
  };
  const auto drive = [](std::size_t probe_limit, std::size_t draw_probe_limit, bool audit) {
    lcv::test::LinearCycleSolver solver;
    lcv::GuidedSampler sampler;
    lcv::GuidedSamplerOptions options = small_options(7);  // BF, TS alone
    options.probe_limit = probe_limit;
    options.draw_probe_limit = draw_probe_limit;
    options.audit_fallbacks = audit;
    options.audit_every_hypothesis_period = 64;
    options.verifier_horizon = 300;
    Run result;
    EXPECT_TRUE(sampler.init(options, &solver).ok());
    // The square world's revisits for 600 frames, then two distractors a frame within the
    // horizon of 300 frames: fewer constraints arrive than K draws take, and the old ones leave
    // the horizon, so hypotheses run dry.
    lcv::test::FunctionVerifier verifier(lcv::test::square_world_inliers);
    lcv::Pcg32 retrieval(99, 1);
    std::vector<lcv::RetrievalCandidate> candidates;
    candidates.reserve(64);
    for (std::uint32_t frame = 0; frame < 900; ++frame) {
      std::size_t count = SquareWorld::candidates(frame, retrieval, &candidates);
      if (frame >= 600) {
        count = 0;
        candidates.clear();
        for (int n = 0; n < 2; ++n) {
          candidates.push_back({frame - 100 - retrieval.uniform_below(150), 0.1F});
          ++count;
        }
      }
      const lcv::StepReport& report =
          sampler.step(SquareWorld::motion(frame), candidates.data(), count, verifier);
      for (std::size_t n = 0; n < report.verification_count; ++n) {
        result.decisions.push_back(report.verifications[n].id);
      }
    }
    result.statistics = sampler.statistics();
    return result;
  };
  const std::size_t limits[3][2] = {{1, 1}, {1, 0}, {256, 256}};  // probe_limit, draw_probe_limit
  for (const auto& limit : limits) {
    const std::size_t probe_limit = limit[0];
    const std::size_t draw_probe_limit = limit[1];
    SCOPED_TRACE(draw_probe_limit);
    SCOPED_TRACE(probe_limit);
    const Run plain = drive(probe_limit, draw_probe_limit, false);
    const Run audited = drive(probe_limit, draw_probe_limit, true);
    EXPECT_EQ(plain.decisions, audited.decisions);
    EXPECT_EQ(plain.statistics.trajectory_fallbacks, audited.statistics.trajectory_fallbacks);
    EXPECT_EQ(plain.statistics.fallback_audit.none_consistent, 0U);  // off: nothing counted
    const lcv::GuidedSamplerStatistics::FallbackAudit& audit = audited.statistics.fallback_audit;
    EXPECT_EQ(
        audit.invalid_hypothesis + audit.none_consistent + audit.missed_no_blocks + audit.missed,
        audited.statistics.trajectory_fallbacks);
    EXPECT_GT(audit.none_consistent, 0U);
    // Every 64th none_consistent fallback is checked against the other hypotheses.
    EXPECT_EQ(audit.checked_every_hypothesis, (audit.none_consistent + 63) / 64);
    EXPECT_LE(audit.none_for_any_hypothesis, audit.checked_every_hypothesis);
    std::printf(
        "probe_limit %zu, draw_probe_limit %zu: fallbacks %llu: none %llu, no blocks %llu, "
        "missed %llu; none for any %llu of %llu\n",
        probe_limit, draw_probe_limit,
        static_cast<unsigned long long>(audited.statistics.trajectory_fallbacks),
        static_cast<unsigned long long>(audit.none_consistent),
        static_cast<unsigned long long>(audit.missed_no_blocks),
        static_cast<unsigned long long>(audit.missed),
        static_cast<unsigned long long>(audit.none_for_any_hypothesis),
        static_cast<unsigned long long>(audit.checked_every_hypothesis));
    if (probe_limit == 1 && draw_probe_limit == 1) {
      EXPECT_GT(audit.missed, audit.none_consistent);
      EXPECT_EQ(audit.missed_no_blocks, 0U);  // a draw never takes another's block
    } else if (probe_limit == 1) {
      EXPECT_GT(audit.missed_no_blocks, 0U);  // a draw may take the blocks of the frame's next
    } else {
      EXPECT_LT(audit.missed + audit.missed_no_blocks, audit.none_consistent / 50 + 1);
    }
  }
}

TEST(GuidedSampler, BaselinesVerifyTheCurrentFramesBestCandidates) {
  for (const bool exhaustive : {false, true}) {
    lcv::test::LinearCycleSolver solver;
    lcv::GuidedSampler sampler;
    lcv::GuidedSamplerOptions options = small_options(1);
    options.setting = exhaustive ? lcv::exhaustive_setting() : lcv::newest_first_setting();
    ASSERT_TRUE(sampler.init(options, &solver).ok());
    run(sampler, 400, [&](const lcv::StepReport& report) {
      if (report.constraints_added == 0) {
        ASSERT_EQ(report.verification_count, 0U);
        return;
      }
      ASSERT_EQ(report.verification_count,
                exhaustive ? report.constraints_added
                           : std::min<std::size_t>(5, report.constraints_added));
      for (std::size_t n = 0; n < report.verification_count; ++n) {
        ASSERT_EQ(report.verifications[n].query, report.frame);  // the current frame only
        if (n > 0) {
          ASSERT_GE(sampler.constraints().find(report.verifications[n - 1].id)->score,
                    sampler.constraints().find(report.verifications[n].id)->score);
        }
      }
    });
  }
}

TEST(GuidedSampler, TrajectorySamplingFindsMoreTrueLoopsThanUniform) {
  double matched_ratio[2] = {0.0, 0.0};
  const int settings[2] = {1, 3};  // uniform vs TS with uniform hypotheses
  for (int s = 0; s < 2; ++s) {
    lcv::test::LinearCycleSolver solver;
    lcv::GuidedSampler sampler;
    ASSERT_TRUE(sampler.init(small_options(settings[s]), &solver).ok());
    run(sampler, 1500, [](const lcv::StepReport&) {});
    matched_ratio[s] = static_cast<double>(sampler.statistics().matched) /
                       static_cast<double>(sampler.statistics().verifications);
  }
  // With the square world's hypotheses, TS draws constraints that hypotheses make consistent.
  std::printf("matched ratio: uniform %.3f, TS %.3f\n", matched_ratio[0], matched_ratio[1]);
  EXPECT_GT(matched_ratio[1], 1.5 * matched_ratio[0])
      << "uniform " << matched_ratio[0] << ", TS " << matched_ratio[1];
}

TEST(GuidedSampler, InitRejectsBadOptions) {
  lcv::test::LinearCycleSolver solver;
  lcv::GuidedSampler sampler;
  lcv::GuidedSamplerOptions options = small_options(1);
  EXPECT_FALSE(sampler.init(options, nullptr).ok());
  options.setting.probabilities.trajectory = 0.8;
  options.setting.probabilities.neighbour = 0.5;
  const lcv::Status status = sampler.init(options, &solver);
  EXPECT_EQ(status.code(), lcv::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(status.message()).find("P_TS + P_NS <= 1"), std::string::npos);
}
