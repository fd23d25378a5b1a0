// report.json (issue 13): a '"' in the source name and a non-finite value once made invalid JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "lcv/core/json_writer.hpp"

namespace {

// Runs `write` on a JsonWriter over a memory stream and returns the text.
template <typename Write>
std::string written(Write write, std::size_t* non_finite = nullptr) {
  char* buffer = nullptr;
  std::size_t size = 0;
  std::FILE* stream = ::open_memstream(&buffer, &size);
  lcv::JsonWriter json(stream);
  write(json);
  if (non_finite != nullptr) {
    *non_finite = json.non_finite_count();
  }
  std::fclose(stream);
  std::string text(buffer, size);
  std::free(buffer);
  return text;
}

TEST(JsonWriter, StringsAreEscaped) {
  EXPECT_EQ(lcv::json_quoted("replay:/data/my \"best\" run\\x\n\t\x01"),
            "\"replay:/data/my \\\"best\\\" run\\\\x\\u000a\\u0009\\u0001\"");
  // Invalid UTF-8 is replaced (the one escaping rule of lcv/core/text_format.hpp).
  EXPECT_EQ(lcv::json_quoted("a\xff"), "\"a\\ufffd\"");
  const std::string text = written([](lcv::JsonWriter& json) {
    json.begin_object();
    json.key("source");
    json.string("a\"b");
    json.key("k\"ey");
    json.integer(-3);
    json.end_object();
  });
  EXPECT_EQ(text, "{\n  \"source\": \"a\\\"b\",\n  \"k\\\"ey\": -3\n}");
}

TEST(JsonWriter, NonFiniteNumbersAreNullAndCounted) {
  std::size_t non_finite = 0;
  const std::string text = written(
      [](lcv::JsonWriter& json) {
        json.begin_object();
        json.key("ate");
        json.real(std::numeric_limits<double>::infinity(), 3);
        json.key("recall");
        json.real(-std::nan(""), 3);
        json.key("list");
        json.begin_array();
        json.real(0.5, 2);
        json.real(-std::numeric_limits<double>::infinity());
        json.unsigned_integer(18446744073709551615U);
        json.boolean(true);
        json.null();
        json.end_array();
        json.key("nested");
        json.begin_object();
        json.key("x");
        json.raw("{}");
        json.end_object();
        json.end_object();
      },
      &non_finite);
  EXPECT_EQ(non_finite, 3U);
  EXPECT_EQ(text,
            "{\n  \"ate\": null,\n  \"recall\": null,\n  \"list\": [0.50, null, "
            "18446744073709551615, true, null],\n  \"nested\": {\"x\": {}}\n}");
}

}  // namespace

// The member helpers the demo's report.json and lcv_eval's report share.
TEST(JsonWriter, MembersAndCountsThatWereNotMeasured) {
  const std::string text = written([](lcv::JsonWriter& json) {
    json.begin_object();
    json.member_string("route", "a\"b");
    json.member_real("metres", 12.345, 1);
    json.member_unsigned("frames", 18446744073709551615ULL);
    json.member_count_or_null("allocations_after_init", -1);
    json.member_count_or_null("outside_pipeline", 0);
    json.end_object();
    json.finish();
  });
  EXPECT_EQ(
      text,
      "{\n  \"route\": \"a\\\"b\",\n  \"metres\": 12.3,\n  \"frames\": 18446744073709551615,\n"
      "  \"allocations_after_init\": null,\n  \"outside_pipeline\": 0\n}\n");
}
