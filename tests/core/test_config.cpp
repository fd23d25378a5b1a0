#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include "lcv/core/config.hpp"

namespace {

struct Parameters {
  int pairs_per_frame = 0;
  std::size_t capacity = 0;
  double threshold_m = 0.0;
  float probability = 0.0F;
  bool robust = false;
  std::string strategy;
  double camera[4] = {};
};

lcv::ConfigSchema make_schema(Parameters* p) {
  lcv::ConfigSchema schema;
  schema.add_integer("guided_sampling.pairs_per_frame", &p->pairs_per_frame, 5, 1, 1000,
                     "K: verifications per frame");
  schema.add_integer<std::size_t>("guided_sampling.capacity", &p->capacity, 100000, 1,
                                  std::size_t{1} << 40U, "constraints held");
  schema.add_real("guided_sampling.consistency_threshold_m", &p->threshold_m, 10.0, 0.0, 1000.0,
                  "T_p");
  schema.add_real("guided_sampling.probability_ts", &p->probability, 0.5F, 0.0F, 1.0F, "P_TS");
  schema.add_bool("map.robust", &p->robust, true, "robust kernel on loop edges");
  schema.add_string("guided_sampling.strategy", &p->strategy, "df", "hypothesis rule",
                    {"uniform", "bf", "df"});
  schema.add_real_array("camera.intrinsics", p->camera, 4, {1, 2, 3, 4}, "fu fv cu cv");
  return schema;
}

lcv::Status load(const std::string& text, Parameters* p, lcv::ConfigReport* report = nullptr,
                 lcv::ConfigLoadOptions options = {}) {
  return lcv::load_config_text(text, "robot.yaml", make_schema(p), report, options);
}

}  // namespace

TEST(Config, EmptyFileGivesDefaults) {
  Parameters p;
  ASSERT_TRUE(load("", &p).ok());
  EXPECT_EQ(p.pairs_per_frame, 5);
  EXPECT_EQ(p.capacity, 100000U);
  EXPECT_EQ(p.threshold_m, 10.0);
  EXPECT_FLOAT_EQ(p.probability, 0.5F);
  EXPECT_TRUE(p.robust);
  EXPECT_EQ(p.strategy, "df");
  EXPECT_EQ(p.camera[3], 4.0);
}

TEST(Config, ReadsNestedValuesOfEveryType) {
  Parameters p;
  lcv::ConfigReport report;
  const lcv::Status status = load(
      "%YAML:1.0\n"
      "guided_sampling:\n"
      "  pairs_per_frame: 10\n"
      "  capacity: 5000000000\n"
      "  consistency_threshold_m: 12.5\n"
      "  probability_ts: 0.25\n"
      "  strategy: bf\n"
      "map:\n"
      "  robust: false\n"
      "camera:\n"
      "  intrinsics: [458.654, 457.296, 367.215, 248.375]\n",
      &p, &report);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(p.pairs_per_frame, 10);
  EXPECT_EQ(p.capacity, 5000000000U);  // beyond 32 bits
  EXPECT_EQ(p.threshold_m, 12.5);
  EXPECT_FLOAT_EQ(p.probability, 0.25F);
  EXPECT_FALSE(p.robust);
  EXPECT_EQ(p.strategy, "bf");
  EXPECT_DOUBLE_EQ(p.camera[0], 458.654);
  EXPECT_EQ(report.keys_set.size(), 7U);
}

TEST(Config, AcceptsFilesWithoutTheYamlDirective) {
  Parameters p;
  const lcv::Status status = load("guided_sampling:\n  pairs_per_frame: 3\n", &p);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(p.pairs_per_frame, 3);
}

TEST(Config, RangeErrorsNameFileKeyAndLimit) {
  Parameters p;
  const lcv::Status status = load("guided_sampling:\n  pairs_per_frame: 0\n", &p);
  EXPECT_EQ(status.code(), lcv::StatusCode::kOutOfRange);
  EXPECT_STREQ(status.message(),
               "robot.yaml: key 'guided_sampling.pairs_per_frame': 0 is below the minimum 1");
  const lcv::Status high = load("guided_sampling:\n  probability_ts: 1.5\n", &p);
  EXPECT_EQ(high.code(), lcv::StatusCode::kOutOfRange);
  EXPECT_STREQ(high.message(),
               "robot.yaml: key 'guided_sampling.probability_ts': 1.5 is above the maximum 1");
}

TEST(Config, TypeErrorsSayWhatWasExpectedAndFound) {
  Parameters p;
  lcv::Status status = load("guided_sampling:\n  pairs_per_frame: five\n", &p);
  EXPECT_EQ(status.code(), lcv::StatusCode::kParseError);
  EXPECT_STREQ(status.message(),
               "robot.yaml: key 'guided_sampling.pairs_per_frame': expected an integer, found the "
               "string 'five'");
  status = load("guided_sampling:\n  pairs_per_frame: 2.5\n", &p);
  EXPECT_EQ(status.code(), lcv::StatusCode::kParseError);
  status = load("map:\n  robust: maybe\n", &p);
  EXPECT_NE(std::string(status.message()).find("expected true or false"), std::string::npos);
  status = load("camera:\n  intrinsics: [1, 2, 3]\n", &p);
  EXPECT_NE(std::string(status.message()).find("expected a sequence of 4 numbers"),
            std::string::npos);
  status = load("guided_sampling:\n  strategy: newest\n", &p);
  EXPECT_EQ(status.code(), lcv::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(status.message()).find("'newest' is not one of 'uniform', 'bf', 'df'"),
            std::string::npos);
  status = load("guided_sampling: 3\n", &p);
  EXPECT_NE(std::string(status.message()).find("key 'guided_sampling': expected a map"),
            std::string::npos);
}

TEST(Config, UnknownKeysAreErrorsUnlessAllowed) {
  Parameters p;
  const std::string text = "guided_sampling:\n  pairs_per_frmae: 4\nextra: 1\n";
  const lcv::Status status = load(text, &p);
  EXPECT_EQ(status.code(), lcv::StatusCode::kInvalidArgument);
  EXPECT_STREQ(status.message(),
               "robot.yaml: key 'guided_sampling.pairs_per_frmae': unknown key (misspelt? no such "
               "parameter is declared)");
  lcv::ConfigReport report;
  lcv::ConfigLoadOptions options;
  options.allow_unknown_keys = true;
  ASSERT_TRUE(load(text, &p, &report, options).ok());
  ASSERT_EQ(report.unknown_keys.size(), 2U);
  EXPECT_EQ(report.unknown_keys[0], "guided_sampling.pairs_per_frmae");
  EXPECT_EQ(report.unknown_keys[1], "extra");
}

TEST(Config, MalformedYamlIsAParseErrorNamingTheFile) {
  Parameters p;
  const lcv::Status status = load("guided_sampling:\n  pairs_per_frame: [1, 2\n", &p);
  EXPECT_EQ(status.code(), lcv::StatusCode::kParseError);
  EXPECT_STREQ(status.message(),
               "robot.yaml: line 2: malformed YAML: '[' opened here is not closed by ']'");
  const lcv::Status with_directive =
      load("%YAML:1.0\nguided_sampling:\n  pairs_per_frame: [1, 2\n", &p);
  EXPECT_STREQ(with_directive.message(),
               "robot.yaml: line 3: malformed YAML: '[' opened here is not closed by ']'");
}

TEST(Config, MissingFileIsNotFound) {
  Parameters p;
  const lcv::Status status =
      lcv::load_config_file("/nonexistent/robot.yaml", make_schema(&p), nullptr);
  EXPECT_EQ(status.code(), lcv::StatusCode::kNotFound);
  EXPECT_STREQ(status.message(),
               "/nonexistent/robot.yaml: cannot open: No such file or directory (the "
               "configuration file)");
}

TEST(Config, LoadsAFileFromDisk) {
  const std::string path = testing::TempDir() + "lcv_test_config.yaml";
  {
    std::ofstream file(path);
    file << "map:\n  robust: yes\nguided_sampling:\n  consistency_threshold_m: 7\n";
  }
  Parameters p;
  const lcv::Status status = lcv::load_config_file(path, make_schema(&p));
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(p.robust);
  EXPECT_EQ(p.threshold_m, 7.0);  // an integer is a valid real
  std::remove(path.c_str());
}

TEST(Config, DescribeListsEveryField) {
  Parameters p;
  const std::string text = make_schema(&p).describe();
  EXPECT_NE(text.find("guided_sampling.pairs_per_frame (integer, default 5, range [1, 1000]): "
                      "K: verifications per frame"),
            std::string::npos);
  EXPECT_NE(text.find("camera.intrinsics (4 reals)"), std::string::npos);
}
