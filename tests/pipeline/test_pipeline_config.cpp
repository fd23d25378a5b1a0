#include "lcv/pipeline/pipeline_config.hpp"

#include <gtest/gtest.h>

#include <string>

namespace lcv {
namespace {

Status load(const std::string& yaml, PipelineConfig* config) {
  ConfigSchema schema;
  declare_pipeline_config(&schema, config);
  apply_config_defaults(schema);
  LCV_RETURN_IF_ERROR(load_config_text(yaml, "demo.yaml", schema));
  return config->finalise();
}

TEST(PipelineConfig, ReadsEveryStage) {
  PipelineConfig config;
  const Status status = load(
      "%YAML:1.0\n"
      "camera: {width: 320, height: 240, focal: 300.0, baseline: 0.2}\n"
      "decoder: {order: right_first, bayer: gbrg}\n"
      "features: {max_features: 300}\n"
      "place_recognition: {vocabulary: v.lcvvoc}\n"
      "verification: {preset: recall, sampson_px: 2.0}\n"
      "guided_sampling: {setting: '12', pairs_per_frame: 3}\n"
      "budget: {frame_ms: 40.0}\n",
      &config);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(config.camera.width, 320U);
  EXPECT_DOUBLE_EQ(config.camera.baseline, 0.2);
  EXPECT_EQ(config.decoder.order, InterleaveOrder::kRightFirst);
  EXPECT_EQ(config.decoder.bayer, BayerPattern::kGbrg);
  EXPECT_EQ(config.decoder.width, 320U);
  EXPECT_EQ(config.odometry.features.max_features, 300U);
  EXPECT_EQ(config.database.max_entries_per_frame, 300U);
  EXPECT_FLOAT_EQ(config.verifier.ransac.sampson_threshold, 2.0F);
  EXPECT_FLOAT_EQ(config.verifier.matching.ratio, 1.0F);  // the recall preset: no ratio test
  EXPECT_EQ(config.sampler_options.pairs_per_frame, 3U);
  EXPECT_EQ(config.map.window, config.sampler_options.window);
  // The sampler's horizon is the frame store's (guided_sampler.hpp, the horizon).
  EXPECT_EQ(config.sampler_options.verifier_horizon, config.frame_store_capacity);
  EXPECT_DOUBLE_EQ(config.budget_ms[8], 40.0);
}

// A metric loop's translation sigma grows with its estimated translation (pipeline_config.hpp):
// the defaults, and the two keys that set it.
TEST(PipelineConfig, MetricLoopSigmaGrowsWithTheLoopsTranslation) {
  PipelineConfig defaults;
  ASSERT_TRUE(load("%YAML:1.0\nplace_recognition: {vocabulary: v.lcvvoc}\n", &defaults).ok());
  EXPECT_DOUBLE_EQ(metric_loop_sigma_m(defaults, SE2(0.0, 0.0, 0.4)), 0.1);
  EXPECT_DOUBLE_EQ(metric_loop_sigma_m(defaults, SE2(3.0, -4.0, 0.0)), 0.1 + 2.0 * 5.0);
  EXPECT_LT(metric_loop_sigma_m(defaults, SE2(0.3, 0.0, 0.0)),
            metric_loop_sigma_m(defaults, SE2(0.0, 1.5, 0.0)));
  PipelineConfig fixed;
  const Status status = load(
      "%YAML:1.0\nplace_recognition: {vocabulary: v.lcvvoc}\nmap: {metric_loop_sigma_m: 0.3, "
      "metric_loop_sigma_m_per_m: 0.0}\n",
      &fixed);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_DOUBLE_EQ(metric_loop_sigma_m(fixed, SE2(0.0, 0.0, 0.0)), 0.3);
  EXPECT_DOUBLE_EQ(metric_loop_sigma_m(fixed, SE2(2.0, 1.0, 0.0)), 0.3);
  PipelineConfig negative;
  EXPECT_FALSE(load("%YAML:1.0\nplace_recognition: {vocabulary: v.lcvvoc}\nmap: "
                    "{metric_loop_sigma_m_per_m: -1.0}\n",
                    &negative)
                   .ok());
}

// The stereo match's sub-pixel fit: the parabola by default, the equiangular fit by its key, and
// an unknown value is an error naming the key.
TEST(PipelineConfig, SubpixelFitIsParabolaUnlessSet) {
  PipelineConfig defaults;
  ASSERT_TRUE(load("%YAML:1.0\nplace_recognition: {vocabulary: v.lcvvoc}\n", &defaults).ok());
  EXPECT_EQ(defaults.odometry.subpixel_fit, SubpixelFit::kParabola);
  PipelineConfig equiangular;
  ASSERT_TRUE(load("%YAML:1.0\nplace_recognition: {vocabulary: v.lcvvoc}\nodometry: "
                   "{subpixel_fit: equiangular}\n",
                   &equiangular)
                  .ok());
  EXPECT_EQ(equiangular.odometry.subpixel_fit, SubpixelFit::kEquiangular);
  PipelineConfig unknown;
  const Status status = load(
      "%YAML:1.0\nplace_recognition: {vocabulary: v.lcvvoc}\nodometry: {subpixel_fit: cubic}\n",
      &unknown);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(std::string(status.message()).find("odometry.subpixel_fit"), std::string::npos)
      << status.message();
}

// The own ORB's pattern rotations: 120 by default, any divisor of 360 by its key, others refused
// with the key named.
TEST(PipelineConfig, AngleBinsMustDivide360) {
  PipelineConfig defaults;
  ASSERT_TRUE(load("%YAML:1.0\nplace_recognition: {vocabulary: v.lcvvoc}\n", &defaults).ok());
  EXPECT_EQ(defaults.odometry.features.angle_bins, 120U);
  PipelineConfig fine;
  ASSERT_TRUE(
      load("%YAML:1.0\nplace_recognition: {vocabulary: v.lcvvoc}\nfeatures: {angle_bins: 360}\n",
           &fine)
          .ok());
  EXPECT_EQ(fine.odometry.features.angle_bins, 360U);
  PipelineConfig odd;
  const Status status = load(
      "%YAML:1.0\nplace_recognition: {vocabulary: v.lcvvoc}\nfeatures: {angle_bins: 7}\n", &odd);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(std::string(status.message()).find("features.angle_bins"), std::string::npos)
      << status.message();
}

TEST(PipelineConfig, ErrorsNameTheKey) {
  {
    PipelineConfig config;
    const Status status = load("%YAML:1.0\ncamera: {widht: 3}\n", &config);
    ASSERT_FALSE(status.ok());
    EXPECT_NE(std::string(status.message()).find("camera.widht"), std::string::npos)
        << status.message();
  }
  {
    PipelineConfig config;
    const Status status =
        load("%YAML:1.0\ndecoder: {bayer: xyzw}\nplace_recognition: {vocabulary: v}\n", &config);
    ASSERT_FALSE(status.ok());
    EXPECT_NE(std::string(status.message()).find("decoder.bayer"), std::string::npos)
        << status.message();
  }
  {
    PipelineConfig config;
    const Status status = load("%YAML:1.0\ncamera: {width: 3}\n", &config);
    ASSERT_FALSE(status.ok());
    EXPECT_NE(std::string(status.message()).find("camera.width"), std::string::npos)
        << status.message();
  }
  {
    PipelineConfig config;  // no vocabulary
    const Status status = load("%YAML:1.0\ncamera: {width: 640}\n", &config);
    ASSERT_FALSE(status.ok());
    EXPECT_NE(std::string(status.message()).find("place_recognition.vocabulary"), std::string::npos)
        << status.message();
  }
  {
    PipelineConfig config;
    const Status status =
        load("%YAML:1.0\ncalibration: {euroc_left: a.yaml}\nplace_recognition: {vocabulary: v}\n",
             &config);
    ASSERT_FALSE(status.ok());
    EXPECT_NE(std::string(status.message()).find("euroc_right"), std::string::npos);
  }
}

}  // namespace
}  // namespace lcv
