// Regression tests: bad configuration inputs (issue 13, "Aborts from small inputs" and "Silent
// wrong results"). Each must end in a Status naming the file, the line or key and the reason —
// never an abort, a signal or a silently wrong value.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <string>

#include <sys/stat.h>

#include "lcv/core/config.hpp"
#include "lcv/core/yaml.hpp"

namespace {

struct Camera {
  std::uint32_t width = 0;
  std::int64_t big = 0;
  double focal = 0.0;
};

lcv::ConfigSchema make_schema(Camera* c) {
  lcv::ConfigSchema schema;
  schema.add_integer<std::uint32_t>("camera.width", &c->width, 640, 64, 8192, "image width");
  schema.add_integer<std::int64_t>("camera.big", &c->big, 0, -(std::int64_t{1} << 53),
                                   std::int64_t{1} << 53, "a wide integer");
  schema.add_real("camera.focal", &c->focal, 400.0, 1.0, 1e5, "focal length");
  return schema;
}

lcv::Status load(const std::string& text, Camera* c) {
  return lcv::load_config_text(text, "robot.yaml", make_schema(c));
}

bool contains(const lcv::Status& status, const char* text) {
  return std::string(status.message()).find(text) != std::string::npos;
}

TEST(ConfigBadInputs, FlowStyleIntegerBeyond32BitsIsOutOfRangeNotWrapped) {
  Camera c;
  // 4294967936 = 2^32 + 640: OpenCV alone wraps it to 640.
  const lcv::Status status = load("camera: {width: 4294967936}\n", &c);
  EXPECT_EQ(status.code(), lcv::StatusCode::kOutOfRange) << status.message();
  EXPECT_TRUE(contains(status, "camera.width")) << status.message();
  EXPECT_TRUE(contains(status, "4294967936")) << status.message();
  // Block style too, and flow style in range still works.
  EXPECT_EQ(load("camera:\n  width: 4294967936\n", &c).code(), lcv::StatusCode::kOutOfRange);
  ASSERT_TRUE(load("camera: {width: 1280, big: 5000000000}\n", &c).ok());
  EXPECT_EQ(c.width, 1280U);
  EXPECT_EQ(c.big, 5000000000);
  ASSERT_TRUE(load("camera: {big: -9007199254740992}\n", &c).ok());
  EXPECT_EQ(c.big, -9007199254740992);
}

TEST(ConfigBadInputs, HexAndOctalIntegersAreRejectedWithTheLine) {
  Camera c;
  lcv::Status status = load("# comment\ncamera.width: 0x100000280\n", &c);
  EXPECT_EQ(status.code(), lcv::StatusCode::kParseError);
  EXPECT_TRUE(contains(status, "robot.yaml: line 2")) << status.message();
  EXPECT_TRUE(contains(status, "hexadecimal")) << status.message();
  status = load("camera:\n  width: 0x100000280\n", &c);
  EXPECT_TRUE(contains(status, "line 2")) << status.message();
  status = load("camera:\n  width: 01200\n", &c);
  EXPECT_EQ(status.code(), lcv::StatusCode::kParseError);
  EXPECT_TRUE(contains(status, "octal")) << status.message();
  // Reals with leading zeros and exponents are not integer literals.
  ASSERT_TRUE(load("camera: {focal: 0.5e+03}\n", &c).ok());
  EXPECT_EQ(c.focal, 500.0);
  ASSERT_TRUE(load("camera:\n  focal: 1.5e+01\n", &c).ok());
  // Quoted text and comments are not checked.
  lcv::ConfigSchema schema;
  std::string name;
  schema.add_string("name", &name, "", "a name");
  ASSERT_TRUE(lcv::load_config_text("name: \"0x10 007\" # 0x20\n", "n.yaml", schema).ok());
  EXPECT_EQ(name, "0x10 007");
}

TEST(ConfigBadInputs, IntegersBeyondTwoToThe53AreRejected) {
  Camera c;
  const lcv::Status status = load("camera:\n  big: 99999999999999999999\n", &c);
  EXPECT_EQ(status.code(), lcv::StatusCode::kParseError);
  EXPECT_TRUE(contains(status, "line 2")) << status.message();
  EXPECT_TRUE(contains(status, "out of range")) << status.message();
}

TEST(ConfigBadInputs, DuplicateKeysAreAnError) {
  Camera c;
  lcv::Status status = load("camera:\n  width: 800\n  width: 1024\n", &c);
  EXPECT_EQ(status.code(), lcv::StatusCode::kParseError);
  EXPECT_TRUE(contains(status, "'camera.width'")) << status.message();
  EXPECT_TRUE(contains(status, "twice")) << status.message();
  status = load("camera: {focal: 300}\ncamera: {focal: 500}\n", &c);
  EXPECT_TRUE(contains(status, "'camera'")) << status.message();
}

TEST(ConfigBadInputs, TextAfterANulByteIsAnError) {
  Camera c;
  const std::string text = std::string("camera:\n  width: 800\n\0  width: 100000\n", 37);
  const lcv::Status status = load(text, &c);
  EXPECT_EQ(status.code(), lcv::StatusCode::kParseError);
  EXPECT_TRUE(contains(status, "line 3")) << status.message();
  EXPECT_TRUE(contains(status, "NUL")) << status.message();
}

TEST(ConfigBadInputs, ADirectoryIsNotAConfigurationFile) {
  Camera c;
  const std::string dir = testing::TempDir() + "lcv_config_dir.yaml";
  ::mkdir(dir.c_str(), 0755);
  const lcv::Status status = lcv::load_config_file(dir, make_schema(&c));
  EXPECT_EQ(status.code(), lcv::StatusCode::kInvalidArgument) << status.message();
  EXPECT_TRUE(contains(status, "directory")) << status.message();
  EXPECT_TRUE(contains(status, dir.c_str())) << status.message();
}

TEST(ConfigBadInputs, HundredThousandNestedBracketsAreAnErrorNotAStackOverflow) {
  Camera c;
  const lcv::Status status = load("camera: " + std::string(100000, '['), &c);
  EXPECT_EQ(status.code(), lcv::StatusCode::kParseError);
  EXPECT_TRUE(contains(status, "line 1")) << status.message();
  EXPECT_TRUE(contains(status, "nested more than 64")) << status.message();
  // Block nesting by dashes on one line ("- - - - ...") too.
  std::string dashes;
  for (int k = 0; k < 50000; ++k) {
    dashes += "- ";
  }
  EXPECT_EQ(load(dashes + "1\n", &c).code(), lcv::StatusCode::kParseError);
  // 64 levels are accepted.
  const std::string text = "x: " + std::string(64, '[') + "1" + std::string(64, ']') + "\n";
  lcv::YamlNode root;
  EXPECT_TRUE(lcv::parse_yaml(text, "x.yaml", &root).ok());
}

TEST(ConfigBadInputs, ALineIndentedLessThanTheFirstIsAnErrorNotAnEndlessParse) {
  // OpenCV 4.6's reader loops forever on this (a fuzz finding: tests/fuzz/regression/calibration).
  Camera c;
  const lcv::Status status = load(" L: 0\n-x--\nl\n", &c);
  EXPECT_EQ(status.code(), lcv::StatusCode::kParseError);
  EXPECT_TRUE(contains(status, "line 2")) << status.message();
  EXPECT_TRUE(contains(status, "a second root node")) << status.message();
  // An indented document is fine as long as no line goes left of its first; comments, blank
  // lines and document markers do not count.
  lcv::YamlNode root;
  EXPECT_TRUE(
      lcv::parse_yaml("%YAML:1.0\n---\n  camera:\n# note\n\n    width: 640\n", "x.yaml", &root)
          .ok());
}

TEST(ConfigBadInputs, OversizedFileIsRejectedBeforeParsing) {
  Camera c;
  const lcv::Status status = load(std::string((1U << 20) + 1U, ' '), &c);
  EXPECT_EQ(status.code(), lcv::StatusCode::kOutOfRange);
  EXPECT_TRUE(contains(status, "limit")) << status.message();
}

TEST(ConfigBadInputs, MalformedYamlNamesTheLine) {
  Camera c;
  const lcv::Status status = load("camera:\n  width: 800\n   focal: [1, 2\n", &c);
  EXPECT_EQ(status.code(), lcv::StatusCode::kParseError);
  EXPECT_TRUE(contains(status, "robot.yaml")) << status.message();
}

}  // namespace
