// The strict YAML reader (lib/atshift/io/yaml_reader.hpp) on its own: each accessor reads what it
// promises and refuses everything else with an InputError "FILE:LINE: ITEM: what was expected",
// the line and item those of the offending entry (a key without a value: the key's line); maps
// refuse duplicate and unknown keys and name missing ones; a missing file, a directory, an empty
// document and a syntax error are errors too.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "atshift/core/input_error.hpp"
#include "atshift/io/yaml_reader.hpp"
#include "support/temporary_directory.hpp"

namespace atshift {
namespace {

const char* const kFile = "case.yaml";

// The InputError `read` throws (the test fails when it throws none).
InputError errorOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", 0, "", "none");
}

void expectError(const InputError& e, int line, const std::string& item, const std::string& detail) {
  EXPECT_EQ(e.file(), kFile);
  EXPECT_EQ(e.line(), line) << e.what();
  EXPECT_EQ(e.item(), item) << e.what();
  EXPECT_EQ(e.detail(), detail) << e.what();
}

YamlNode value(const std::string& text, const std::string& key) {
  YamlMap map(YamlNode::parse(text, kFile));
  return map.required(key);
}

TEST(YamlReader, ReadsScalarsListsAndMapsInFileOrder) {
  const YamlNode root = YamlNode::parse("name: P1\nratio: -2.5e-3\nteeth: 42\nlist: [1, 2.5, -3]\n"
                                        "bodies:\n  sun: 1\n  ring: 2\n",
                                        kFile);
  YamlMap map(root);
  EXPECT_EQ(map.required("name").asName(), "P1");
  EXPECT_EQ(map.required("ratio").asFinite(), -2.5e-3);
  EXPECT_EQ(map.required("teeth").asInteger(), 42);
  EXPECT_EQ(map.required("list").asFiniteList(3), (std::vector<double>{1.0, 2.5, -3.0}));
  YamlMap bodies(map.required("bodies"));
  const auto entries = bodies.entries();
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0].first, "sun");
  EXPECT_EQ(entries[1].first, "ring");
  EXPECT_EQ(entries[1].second.item(), "bodies.ring");
  EXPECT_EQ(entries[1].second.line(), 7);
  EXPECT_NO_THROW(bodies.finish({}));  // entries() marked every key
  EXPECT_NO_THROW(map.finish({"name", "ratio", "teeth", "list", "bodies"}));
  YamlNode absent;
  EXPECT_FALSE(map.optional("other", &absent));
  EXPECT_FALSE(map.has("other"));
}

TEST(YamlReader, NumbersOutsideWhatIsAskedNameTheirLineAndItem) {
  const std::string text = "a: 1\nx: .nan\ny: abc\nz: [1]\np: 0\nn: -1\nw: 1.5\ne: \"\"\nm: {k: 1}\n";
  expectError(errorOf([&] { value(text, "x").asFinite(); }), 2, "x", "expected a finite number, got '.nan'");
  expectError(errorOf([&] { value(text, "y").asFinite(); }), 3, "y", "expected a number, got 'abc'");
  expectError(errorOf([&] { value(text, "z").asFinite(); }), 4, "z", "expected a number, got 'a non-scalar'");
  expectError(errorOf([&] { value(text, "p").asPositive(); }), 5, "p", "expected a positive number, got 0");
  expectError(errorOf([&] { value(text, "n").asNonNegative(); }), 6, "n", "expected a non-negative number, got -1");
  expectError(errorOf([&] { value(text, "w").asInteger(); }), 7, "w", "expected a whole number, got '1.5'");
  expectError(errorOf([&] { value(text, "e").asName(); }), 8, "e", "expected a non-empty name");
  expectError(errorOf([&] { value(text, "m").asString(); }), 9, "m", "expected a text value");
  EXPECT_EQ(std::string(errorOf([&] { value(text, "x").asFinite(); }).what()),
            "case.yaml:2: x: expected a finite number, got '.nan'");
}

TEST(YamlReader, AKeyWithoutAValueIsReportedAtTheKeysLine) {
  const InputError e = errorOf([] { value("a: 1\n\nspeed:\nb: 2\n", "speed").asFinite(); });
  EXPECT_EQ(e.line(), 3) << e.what();
  EXPECT_EQ(e.item(), "speed");
}

TEST(YamlReader, ListElementsAreNamedByTheirIndexAndLine) {
  expectError(errorOf([] { value("list:\n  - 1\n  - two\n", "list").asFiniteList(); }), 3, "list[1]",
              "expected a number, got 'two'");
  expectError(errorOf([] { value("list: [1, 2]\n", "list").asFiniteList(3); }), 1, "list",
              "expected a list of at least 3 numbers, got 2");
  expectError(errorOf([] { value("list: 3\n", "list").elements(); }), 1, "list", "expected a list [ ... ]");
}

TEST(YamlReader, MapsRefuseDuplicateUnknownAndMissingKeys) {
  expectError(errorOf([] { YamlMap(YamlNode::parse("a: 1\nb: 2\na: 3\n", kFile)); }), 3, "a",
              "duplicate key (first given on line 1)");
  expectError(errorOf([] {
                YamlMap map(YamlNode::parse("outer:\n  inner: 1\n  typo: 2\n", kFile));
                YamlMap outer(map.required("outer"));
                outer.required("inner");
                outer.finish({"inner", "other"});
              }),
              3, "outer.typo", "unknown key 'typo', expected one of: inner, other");
  expectError(errorOf([] {
                YamlMap map(YamlNode::parse("outer:\n  inner: 1\n", kFile));
                YamlMap(map.required("outer")).required("missing");
              }),
              2, "outer.missing", "missing required key 'missing'");
  expectError(errorOf([] { YamlMap(YamlNode::parse("- 1\n- 2\n", kFile)); }), 1, "",
              "expected a mapping of keys to values");
}

TEST(YamlReader, FilesThatCannotBeReadOrParsedAreInputErrors) {
  expectError(errorOf([] { YamlNode::parse("", kFile); }), 0, "", "file is empty, expected a YAML mapping");
  expectError(errorOf([] { YamlNode::parse("~\n", kFile); }), 0, "", "file is empty, expected a YAML mapping");
  const InputError syntax = errorOf([] { YamlNode::parse("a: 1\nb: [1, 2\nc: 3\n", kFile); });
  EXPECT_GT(syntax.line(), 1) << syntax.what();
  EXPECT_EQ(syntax.detail().rfind("YAML syntax error: ", 0), 0u) << syntax.what();
  const std::string missing = "/nonexistent-atshift-dir/none.yaml";
  const InputError absent = errorOf([&] { YamlNode::loadFile(missing); });
  EXPECT_EQ(absent.file(), missing);
  EXPECT_EQ(absent.detail(), "cannot open file for reading");
  const InputError directory = errorOf([] { YamlNode::loadFile("/tmp"); });
  EXPECT_EQ(directory.detail(), "is a directory, expected a file");
}

TEST(YamlReader, LoadsAFileAndNamesItInItsMessages) {
  const testing::TemporaryDirectory directory("yaml-reader");
  const std::string path = directory.file("file.yaml");
  std::ofstream(path) << "a: 1\nb: -0.5\n";
  YamlMap map(YamlNode::loadFile(path));
  EXPECT_EQ(map.required("a").asFinite(), 1.0);
  const InputError e = errorOf([&] { map.required("b").asPositive(); });
  EXPECT_EQ(std::string(e.what()), path + ":2: b: expected a positive number, got -0.5");
}

}  // namespace
}  // namespace atshift
