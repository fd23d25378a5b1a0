// lcv's YAML reader (lcv/core/yaml.hpp): the subset lcv's files use parses to the right tree, and
// everything outside it is a kParseError naming the line — including the inputs on which OpenCV
// 4.6's reader, which it replaced, loops forever (fuzz findings, tests/fuzz/regression/).
#include <gtest/gtest.h>

#include <string>

#include "lcv/core/yaml.hpp"

namespace {

using lcv::YamlNode;

lcv::Status parse(const std::string& text, YamlNode* root) {
  return lcv::parse_yaml(text, "t.yaml", root);
}

bool contains(const lcv::Status& status, const char* text) {
  return std::string(status.message()).find(text) != std::string::npos;
}

// Expects a parse error whose message has `line` ("line N") and `what`.
void expect_error(const std::string& text, const char* line, const char* what) {
  YamlNode root;
  const lcv::Status status = parse(text, &root);
  const std::string shown = text.substr(0, 60);
  EXPECT_EQ(status.code(), lcv::StatusCode::kParseError) << shown;
  EXPECT_TRUE(contains(status, line)) << shown << " -> " << status.message();
  EXPECT_TRUE(contains(status, what)) << shown << " -> " << status.message();
  EXPECT_TRUE(root.is_null());
}

TEST(Yaml, ReadsTheEurocSensorLayout) {
  // EuRoC's sensor.yaml as distributed: directive, comments, a tagged map, a flow sequence over
  // four lines, a trailing comment after a value.
  const std::string text =
      "%YAML:1.0\n"
      "# General sensor definitions.\n"
      "sensor_type: camera\n"
      "comment: VI-Sensor cam0 (MT9M034)\n"
      "\n"
      "T_BS: !!opencv-matrix\n"
      "  cols: 4\n"
      "  rows: 4\n"
      "  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,\n"
      "         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,\n"
      "        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,\n"
      "         0.0, 0.0, 0.0, 1.0]\n"
      "rate_hz: 20\n"
      "resolution: [752, 480]\n"
      "intrinsics: [458.654, 457.296, 367.215, 248.375] #fu, fv, cu, cv\n"
      "distortion_model: radial-tangential\n";
  YamlNode root;
  ASSERT_TRUE(parse(text, &root).ok());
  ASSERT_TRUE(root.is_map());
  EXPECT_EQ(root.size(), 7U);
  EXPECT_EQ(root.find("comment")->text(), "VI-Sensor cam0 (MT9M034)");
  const YamlNode* body = root.find("T_BS");
  ASSERT_NE(body, nullptr);
  ASSERT_TRUE(body->is_map());
  EXPECT_EQ(body->line(), 7U);
  EXPECT_EQ(body->find("rows")->integer(), 4);
  const YamlNode* data = body->find("data");
  ASSERT_TRUE(data->is_sequence());
  ASSERT_EQ(data->size(), 16U);
  EXPECT_EQ(data->child(1).real(), -0.999880929698);
  EXPECT_EQ(data->child(8).line(), 11U);
  EXPECT_EQ(data->child(15).real(), 1.0);
  EXPECT_EQ(root.find("rate_hz")->integer(), 20);
  EXPECT_EQ(root.find("intrinsics")->size(), 4U);
  EXPECT_EQ(root.find("distortion_model")->text(), "radial-tangential");
  EXPECT_EQ(root.find("missing"), nullptr);
}

TEST(Yaml, TypesPlainScalarsAndKeepsQuotedOnesStrings) {
  YamlNode root;
  ASSERT_TRUE(parse("a: 5\nb: -0\nc: +7\nd: 1.5e+01\ne: 1e3\nf: .5\ng: 5.\nh: inf\ni: 1.2.3\n"
                    "j: \"7\"\nk: '0x10'\nl: ~\nm: null\nn:\no: 9007199254740992\n"
                    "p: -9007199254740992\nq: 12:30\n",
                    &root)
                  .ok());
  EXPECT_TRUE(root.find("a")->is_integer());
  EXPECT_EQ(root.find("a")->integer(), 5);
  EXPECT_EQ(root.find("b")->integer(), 0);
  EXPECT_EQ(root.find("c")->integer(), 7);
  EXPECT_EQ(root.find("d")->kind(), YamlNode::Kind::kReal);
  EXPECT_EQ(root.find("d")->real(), 15.0);
  EXPECT_EQ(root.find("e")->real(), 1000.0);
  EXPECT_EQ(root.find("f")->real(), 0.5);
  EXPECT_EQ(root.find("g")->real(), 5.0);
  EXPECT_TRUE(root.find("h")->is_string());  // not a number: non-finite values are refused later
  EXPECT_TRUE(root.find("i")->is_string());
  EXPECT_TRUE(root.find("j")->is_string());
  EXPECT_EQ(root.find("j")->text(), "7");
  EXPECT_EQ(root.find("k")->text(), "0x10");
  EXPECT_TRUE(root.find("l")->is_null());
  EXPECT_TRUE(root.find("m")->is_null());
  EXPECT_TRUE(root.find("n")->is_null());
  EXPECT_EQ(root.find("n")->line(), 14U);
  EXPECT_EQ(root.find("o")->integer(), 9007199254740992);
  EXPECT_EQ(root.find("p")->integer(), -9007199254740992);
  EXPECT_EQ(root.find("q")->text(), "12:30");
  EXPECT_EQ(root.find("a")->describe(), "the integer 5");
  EXPECT_EQ(root.find("j")->describe(), "the string '7'");
}

TEST(Yaml, BlockSequencesInEveryForm) {
  YamlNode root;
  ASSERT_TRUE(
      parse("list:\n- 1\n- [2, 3]\n-\n  a: 4\n- b: 5\n  c: 6\n- - 7\n  - 8\n-\nnext: x\n", &root)
          .ok());
  const YamlNode* list = root.find("list");
  ASSERT_TRUE(list != nullptr && list->is_sequence());
  ASSERT_EQ(list->size(), 6U);
  EXPECT_EQ(list->child(0).integer(), 1);
  EXPECT_EQ(list->child(1).size(), 2U);
  EXPECT_EQ(list->child(2).find("a")->integer(), 4);
  EXPECT_EQ(list->child(3).find("c")->integer(), 6);
  ASSERT_TRUE(list->child(4).is_sequence());
  EXPECT_EQ(list->child(4).child(1).integer(), 8);
  EXPECT_TRUE(list->child(5).is_null());
  EXPECT_EQ(root.find("next")->text(), "x");
  // Indented under the key, and a sequence as the root.
  ASSERT_TRUE(parse("k:\n  - a\n  - b\n", &root).ok());
  EXPECT_EQ(root.find("k")->size(), 2U);
  ASSERT_TRUE(parse("- a\n- b\n", &root).ok());
  EXPECT_TRUE(root.is_sequence());
}

TEST(Yaml, FlowCollectionsQuotesAndLineEnds) {
  YamlNode root;
  ASSERT_TRUE(parse("\xEF\xBB\xBF%YAML 1.2\r\n---\r\ncamera: {width: 320, height: 240,}\r\n"
                    "names: ['it''s', \"a\\\"b\\n\", plain text]\r\n"
                    "nested: {a: [1, {b: 2}], 'c d': }\r\n...\r\n# end\r\n",
                    &root)
                  .ok());
  EXPECT_EQ(root.find("camera")->find("height")->integer(), 240);
  const YamlNode* names = root.find("names");
  EXPECT_EQ(names->child(0).text(), "it's");
  EXPECT_EQ(names->child(1).text(), "a\"b\n");
  EXPECT_EQ(names->child(2).text(), "plain text");
  EXPECT_EQ(root.find("nested")->find("a")->child(1).find("b")->integer(), 2);
  EXPECT_TRUE(root.find("nested")->find("c d")->is_null());
  // Empty documents and comment-only files are a null root.
  ASSERT_TRUE(parse("", &root).ok());
  EXPECT_TRUE(root.is_null());
  ASSERT_TRUE(parse("%YAML:1.0\n---\n# nothing\n", &root).ok());
  EXPECT_TRUE(root.is_null());
}

TEST(Yaml, WhatTheSubsetLeavesOutIsAnErrorWithTheLine) {
  expect_error("a: 1\n\tb: 2\n", "line 2", "tab");
  expect_error("a: &x 1\nb: *x\n", "line 1", "anchors");
  expect_error("a: |\n  text\n", "line 1", "block scalars");
  expect_error("? a\n: b\n", "line 1", "complex keys");
  expect_error("a: 1\rb: 2\n", "line 1", "carriage return");
  expect_error("a: 1\n---\nb: 2\n", "line 2", "second document");
  expect_error("a: 1\n...\nb: 2\n", "line 3", "after the document end");
  expect_error("a: \"open\nb: 2\n", "line 1", "closing quote");
  expect_error("a: \"\\q\"\n", "line 1", "escape");
  expect_error("a: b: c\n", "line 1", "mapping cannot start");
  expect_error("a:\n  b: 1\n   c: 2\n", "line 3", "unexpected indentation");
  expect_error("a: 1\nb\n", "line 2", "expected 'key: value'");
  expect_error("a: [1,, 2]\n", "line 1", "empty element");
  expect_error("a: [1 2\n", "line 1", "not closed");
  expect_error("a: {b: 1 c: 2}\n", "line 1", "expected ',' or '}'");
  expect_error("a: - 1\n", "line 1", "block sequence cannot start");
  expect_error("a: 1\n- 2\n", "line 2", "sequence entry where a key");
  expect_error("  a: 1\nb: 2\n", "line 2", "second root node");
  expect_error("a: 0x1F\n", "line 1", "hexadecimal");
  expect_error("a: 012\n", "line 1", "leading zero");
  expect_error("a: 9007199254740993\n", "line 1", "out of range");
}

TEST(Yaml, DuplicateKeysNameThePathAndBothLines) {
  expect_error("camera:\n  width: 1\n  height: 2\n  width: 3\n", "line 4", "'camera.width'");
  expect_error("camera:\n  width: 1\n  width: 3\n", "first on line 2", "twice");
  expect_error("camera: {a: 1, b: {c: 1, c: 2}}\n", "line 1", "'camera.b.c'");
}

TEST(Yaml, NestingIsBoundedInBlockAndFlowStyle) {
  YamlNode root;
  std::string block;
  for (int level = 0; level < 64; ++level) {
    block += std::string(static_cast<std::size_t>(level), ' ') + "k:\n";
  }
  block += std::string(64, ' ') + "k: 1\n";
  ASSERT_TRUE(parse(block, &root).ok());  // 65 maps: the root and 64 levels below it
  std::string deeper;
  for (int level = 0; level < 66; ++level) {
    deeper += std::string(static_cast<std::size_t>(level), ' ') + "k:\n";
  }
  deeper += std::string(66, ' ') + "k: 1\n";
  expect_error(deeper, "line 66", "nested more than 64");
  expect_error("a: " + std::string(100000, '['), "line 1", "nested more than 64");
  expect_error(std::string(100000, '['), "line 1", "nested more than 64");
}

TEST(Yaml, InputsOnWhichOpenCvLoopedForeverAreErrors) {
  // Fuzz findings (tests/fuzz/regression/calibration/opencv_yaml_loop_*): OpenCV 4.6's reader
  // never returned on these. Here each is an error in microseconds.
  const std::string cases[] = {
      std::string("%ion: [752, 480]\n  intrinsic%YAML:1.0\n-\xef--\nleft:\n`"),
      std::string(" L: 0\n-x--\nl\n"),
      std::string("%YAML:2.0\n----\xef--\n:\n`"),
      std::string("%YJML:1.0\n---\nL:1.0\n...-\xf3--X\xe3rL:0\n\r-r 03p\n"),
  };
  for (const std::string& text : cases) {
    YamlNode root;
    const lcv::Status status = parse(text, &root);
    EXPECT_EQ(status.code(), lcv::StatusCode::kParseError) << text;
  }
}

TEST(Yaml, ALongRunOfBlanksIsReadOnce) {
  // Review finding: the tab check rescanned the rest of the blanks for every tab, so a blank line
  // of n tabs cost n^2 / 2 steps (200 000 tabs: 27 s; this 1 MB line: about 12 minutes, past
  // ctest's 600-s limit). Now one pass.
  YamlNode root;
  const std::string tabs(1000000, '\t');
  ASSERT_TRUE(parse(tabs + "\na: 1\n", &root).ok());  // a blank line, then content
  EXPECT_EQ(root.find("a")->integer(), 1);
  expect_error(tabs + "a: 1\n", "line 1", "tab in the indentation");
}

TEST(Yaml, FilesAreRegularAndBounded) {
  YamlNode root;
  EXPECT_EQ(lcv::parse_yaml_file("/nonexistent/x.yaml", &root).code(), lcv::StatusCode::kNotFound);
  EXPECT_EQ(lcv::parse_yaml_file("/", &root).code(), lcv::StatusCode::kInvalidArgument);
  lcv::YamlLimits limits;
  limits.max_bytes = 4;
  EXPECT_EQ(lcv::parse_yaml("a: 12\n", "t.yaml", &root, limits).code(),
            lcv::StatusCode::kOutOfRange);
}

}  // namespace
