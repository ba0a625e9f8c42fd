// The JSON writer (lib/atshift/io/json_writer.hpp) on its own: the exact text of a small document
// (pretty and compact), escapes, numbers that round-trip bit for bit, non-finite numbers as null;
// and a round trip through a parser it does not share code with (yaml-cpp reads JSON, through
// the project's strict YAML reader), which finds a null where a number was not finite, naming its
// line and item.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "atshift/core/input_error.hpp"
#include "atshift/io/json_writer.hpp"
#include "atshift/io/yaml_reader.hpp"

namespace atshift {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

std::string smallDocument(bool pretty) {
  std::ostringstream out;
  JsonWriter json(out, pretty);
  json.beginObject().key("a").value(1).key("b").beginArray().value(true).null().endArray();
  json.key("c").beginObject().endObject().key("d").array({0.5, -2.0}).endObject();
  return out.str();
}

TEST(JsonWriter, WritesTheDocumentItIsToldPrettyOrCompact) {
  EXPECT_EQ(smallDocument(true), "{\n  \"a\": 1,\n  \"b\": [\n    true,\n    null\n  ],\n  \"c\": {},\n  \"d\": [0.5, -2]\n}\n");
  EXPECT_EQ(smallDocument(false), "{\"a\":1,\"b\":[true,null],\"c\":{},\"d\":[0.5, -2]}");
}

TEST(JsonWriter, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(JsonWriter::escape("say \"hi\"\\"), "\"say \\\"hi\\\"\\\\\"");
  EXPECT_EQ(JsonWriter::escape("a\nb\tc\rd"), "\"a\\nb\\tc\\rd\"");
  EXPECT_EQ(JsonWriter::escape(std::string("\x01\x1f", 2)), "\"\\u0001\\u001f\"");
  EXPECT_EQ(JsonWriter::escape(std::string("\0", 1)), "\"\\u0000\"");
  EXPECT_EQ(JsonWriter::escape("K3 – Übersetzung"), "\"K3 – Übersetzung\"") << "UTF-8 passes as it is";
}

TEST(JsonWriter, NumbersRoundTripBitForBitAndNonFiniteOnesAreNull) {
  for (const double v : {0.1, 1.0 / 3.0, -0.0, 4.9e-324, DBL_MIN, DBL_MAX, -123456789.123456789, 2.5e-8}) {
    const std::string text = JsonWriter::number(v);
    const double back = std::strtod(text.c_str(), nullptr);
    EXPECT_EQ(std::memcmp(&back, &v, sizeof v), 0) << text;
  }
  EXPECT_EQ(JsonWriter::number(0.1), "0.10000000000000001");
  EXPECT_EQ(JsonWriter::number(kNaN), "null");
  EXPECT_EQ(JsonWriter::number(kInf), "null");
  EXPECT_EQ(JsonWriter::number(-kInf), "null");
  std::ostringstream out;
  JsonWriter(out, false).beginArray().value(kInf).value(kNaN).array({-kInf, 1.0}).endArray();
  EXPECT_EQ(out.str(), "[null,null,[null, 1]]");
}

TEST(JsonWriter, RoundTripsThroughAnIndependentParser) {
  const std::vector<std::string> texts = {"plain", "quote \" and \\ backslash", "line\nbreak\ttab",
                                          std::string("bell\x07", 5), "Übersetzung"};
  const std::vector<double> numbers = {0.1, -1.0 / 3.0, 6.02214076e23, -2.5e-300, 1234.5};
  std::ostringstream out;
  JsonWriter json(out);
  json.beginObject().key("texts").beginArray();
  for (const std::string& t : texts) json.value(t);
  json.endArray().key("numbers").array(numbers).key("count").value(42L).key("flag").value(false);
  json.key("nested").beginObject().key("key with \"quotes\"").value("v").endObject().endObject();

  YamlMap root(YamlNode::parse(out.str(), "round-trip.json"));
  const std::vector<YamlNode> read = root.required("texts").elements();
  ASSERT_EQ(read.size(), texts.size());
  for (std::size_t i = 0; i < texts.size(); ++i) EXPECT_EQ(read[i].asString(), texts[i]) << i;
  EXPECT_EQ(root.required("numbers").asFiniteList(), numbers);
  EXPECT_EQ(root.required("count").asInteger(), 42);
  EXPECT_EQ(root.required("flag").asString(), "false");
  YamlMap nested(root.required("nested"));
  EXPECT_EQ(nested.required("key with \"quotes\"").asString(), "v");
  EXPECT_NO_THROW(root.finish({"texts", "numbers", "count", "flag", "nested"}));
}

TEST(JsonWriter, ANonFiniteNumberReadsBackAsANullThatNamesItsLineAndItem) {
  std::ostringstream out;
  JsonWriter json(out);
  json.beginObject().key("duration").value(0.25).key("peak").value(kInf).endObject();
  YamlMap root(YamlNode::parse(out.str(), "summary.json"));
  EXPECT_EQ(root.required("duration").asFinite(), 0.25);
  try {
    root.required("peak").asFinite();
    ADD_FAILURE() << "null read as a number";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3) << e.what();
    EXPECT_EQ(e.item(), "peak");
    EXPECT_EQ(std::string(e.what()).rfind("summary.json:3: peak: expected a number", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace atshift
