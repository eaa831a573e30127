#pragma once
/// Reading YAML so that every error names file:line:column, the key path, what was expected and what
/// was found. All configuration readers of the project (flowsheets, materials, DEM scenarios) use this.
#include <yaml-cpp/yaml.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace st::core {

/// A place in a configuration file (1-based line and column, as editors show them).
struct Location {
  std::string file;  ///< path as given by the user
  int line = 0;      ///< 1-based; 0 when unknown
  int column = 0;    ///< 1-based; 0 when unknown
  std::string str() const;
};

/// A configuration error with its location and key path; what() is the full message.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(Location where, std::string key_path, std::string expected, std::string found);
  const Location& where() const { return m_where; }
  const std::string& key_path() const { return m_key_path; }
  const std::string& expected() const { return m_expected; }
  const std::string& found() const { return m_found; }

 private:
  Location m_where;
  std::string m_key_path;
  std::string m_expected;
  std::string m_found;
};

/// A YAML node that knows its file and key path.
class ConfigNode {
 public:
  ConfigNode() = default;
  ConfigNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path, YAML::Mark fallback);

  bool defined() const { return m_node.IsDefined() && !m_node.IsNull(); }
  bool is_map() const { return m_node.IsMap(); }
  bool is_list() const { return m_node.IsSequence(); }
  bool is_scalar() const { return m_node.IsScalar(); }
  const std::string& path() const { return m_path; }
  const std::string& file() const { return *m_file; }
  Location location() const;
  const YAML::Node& yaml() const { return m_node; }

  /// Child of a map; undefined (with the parent's location) when the key is absent.
  ConfigNode child(const std::string& key) const;
  /// Element of a list.
  ConfigNode at(std::size_t index) const;
  std::size_t size() const { return m_node.size(); }
  /// Key/value pairs of a map, in file order; the key node carries the key's own location.
  std::vector<std::pair<ConfigNode, ConfigNode>> entries() const;
  /// List elements.
  std::vector<ConfigNode> elements() const;

  /// The scalar text; fails with a located error if this is not a scalar.
  std::string scalar(const std::string& expected = "a scalar value") const;
  /// Fails unless this is a map / list.
  void require_map(const std::string& expected = "a map of keys") const;
  void require_list(const std::string& expected = "a list") const;

  /// Throws a ConfigError at this node.
  [[noreturn]] void fail(const std::string& expected, const std::string& found) const;
  [[noreturn]] void fail(const std::string& expected) const { fail(expected, describe()); }
  /// Short description of what the node holds, for "found ..." parts of messages.
  std::string describe() const;

 private:
  YAML::Node m_node;
  std::shared_ptr<const std::string> m_file = std::make_shared<const std::string>("<memory>");
  std::string m_path;
  YAML::Mark m_mark;
};

/// Parses a YAML file; syntax errors become ConfigErrors with location.
ConfigNode load_yaml_file(const std::string& path);
/// Parses YAML text (tests, overrides); `name` stands in for the file name in messages.
ConfigNode load_yaml_string(const std::string& text, const std::string& name);

/// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b);
/// The closest of `candidates` to `word` (empty when there are none).
std::string closest(const std::string& word, const std::vector<std::string>& candidates);
/// Fails at the first key of `map` not in `allowed`, naming the closest valid key.
void reject_unknown_keys(const ConfigNode& map, const std::vector<std::string>& allowed);

/// Resolves `relative` against the directory of `base_file` (absolute paths stay).
std::string resolve_path(const std::string& base_file, const std::string& relative);

}  // namespace st::core
