#pragma once
// Strict reading of YAML input files on top of yaml-cpp.
//
// Every accessor validates what it reads and throws atshift::InputError naming the file, the
// 1-based line (from yaml-cpp's marks), the item (a dotted path such as "gearsets.P1.sun")
// and what was expected. Maps reject unknown and duplicate keys: yaml-cpp keeps duplicates
// silently and indexing would return the first one, so a typo or a pasted twice key would
// otherwise go unnoticed (unknown and duplicate keys are errors: docs/formats.md §1.1).

#include <yaml-cpp/yaml.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace atshift {

/// A node of a loaded file together with the name of the item it holds.
class YamlNode {
 public:
  YamlNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string item);
  /// An undefined node (the target of YamlMap::optional).
  YamlNode() : file_(std::make_shared<const std::string>()) {}

  /// Reads and parses a whole file; a missing file or a syntax error is an InputError.
  static YamlNode loadFile(const std::string& path);
  /// Parses YAML text; `file_label` names it in messages. A syntax error (any yaml-cpp
  /// exception) or an empty document is an InputError. loadFile reads the file and calls this.
  static YamlNode parse(const std::string& text, const std::string& file_label);

  const std::string& file() const { return *file_; }
  const std::string& item() const { return item_; }
  int line() const;  ///< 1-based, 0 when unknown
  const YAML::Node& raw() const { return node_; }

  [[noreturn]] void fail(const std::string& message) const;

  bool isMap() const { return node_.IsMap(); }
  bool isSequence() const { return node_.IsSequence(); }
  bool isScalar() const { return node_.IsScalar(); }

  /// Scalar accessors: each names what it expected on failure.
  std::string asString() const;
  std::string asName() const;        ///< non-empty scalar
  double asFinite() const;           ///< a finite number
  double asPositive() const;         ///< finite and > 0
  double asNonNegative() const;      ///< finite and >= 0
  long asInteger() const;            ///< an integral number

  /// Sequence accessors.
  std::vector<YamlNode> elements() const;  ///< requires a sequence
  std::vector<double> asFiniteList(std::size_t min_size = 0) const;

 private:
  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string item_;
};

/// A mapping read key by key: construction checks the node is a map with unique scalar keys;
/// finish() rejects any key that no required()/optional() call asked for.
class YamlMap {
 public:
  explicit YamlMap(const YamlNode& node);

  bool has(const std::string& key) const;
  YamlNode required(const std::string& key);
  /// Returns false (and leaves out untouched) when the key is absent.
  bool optional(const std::string& key, YamlNode* out);
  /// All entries in file order, marking every key used (for user-named maps such as bodies).
  std::vector<std::pair<std::string, YamlNode>> entries();
  /// Throws on the first key not asked for, listing what was allowed.
  void finish(const std::vector<std::string>& allowed) const;

  const YamlNode& node() const { return node_; }

 private:
  struct Entry {
    std::string key;
    YAML::Node key_node;
    YAML::Node value;
    bool used = false;
  };
  YamlNode child(const Entry& entry) const;
  YamlNode node_;
  std::vector<Entry> entries_;
};

}  // namespace atshift
