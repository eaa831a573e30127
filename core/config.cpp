#include "core/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace st::core {

std::string Location::str() const {
  std::ostringstream out;
  out << file;
  if (line > 0) out << ':' << line << ':' << column;
  return out.str();
}

namespace {
std::string compose(const Location& where, const std::string& path, const std::string& expected,
                    const std::string& found) {
  std::string msg = where.str() + ": ";
  if (!path.empty()) msg += "'" + path + "': ";
  msg += "expected " + expected;
  if (!found.empty()) msg += ", found " + found;
  return msg;
}
}  // namespace

ConfigError::ConfigError(Location where, std::string key_path, std::string expected, std::string found)
    : std::runtime_error(compose(where, key_path, expected, found)),
      m_where(std::move(where)),
      m_key_path(std::move(key_path)),
      m_expected(std::move(expected)),
      m_found(std::move(found)) {}

ConfigNode::ConfigNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path,
                       YAML::Mark fallback)
    : m_node(std::move(node)), m_file(std::move(file)), m_path(std::move(path)), m_mark(fallback) {
  if (m_node.IsDefined() && m_node.Mark().line >= 0) m_mark = m_node.Mark();
}

Location ConfigNode::location() const {
  Location loc;
  loc.file = *m_file;
  if (m_mark.line >= 0) {
    loc.line = m_mark.line + 1;
    loc.column = m_mark.column + 1;
  }
  return loc;
}

ConfigNode ConfigNode::child(const std::string& key) const {
  const std::string p = m_path.empty() ? key : m_path + "." + key;
  if (!m_node.IsMap()) return ConfigNode(YAML::Node(YAML::NodeType::Undefined), m_file, p, m_mark);
  // Search by key text so that we keep the key's own mark for absent values.
  for (auto it = m_node.begin(); it != m_node.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == key) {
      YAML::Mark mark = it->second.Mark().line >= 0 ? it->second.Mark() : it->first.Mark();
      return ConfigNode(it->second, m_file, p, mark);
    }
  }
  return ConfigNode(YAML::Node(YAML::NodeType::Undefined), m_file, p, m_mark);
}

ConfigNode ConfigNode::at(std::size_t index) const {
  const std::string p = m_path + "[" + std::to_string(index) + "]";
  if (!m_node.IsSequence() || index >= m_node.size())
    return ConfigNode(YAML::Node(YAML::NodeType::Undefined), m_file, p, m_mark);
  return ConfigNode(m_node[index], m_file, p, m_mark);
}

std::vector<std::pair<ConfigNode, ConfigNode>> ConfigNode::entries() const {
  std::vector<std::pair<ConfigNode, ConfigNode>> out;
  if (!m_node.IsMap()) return out;
  for (auto it = m_node.begin(); it != m_node.end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string("?");
    const std::string p = m_path.empty() ? key : m_path + "." + key;
    out.emplace_back(ConfigNode(it->first, m_file, p, it->first.Mark()),
                     ConfigNode(it->second, m_file, p, it->first.Mark()));
  }
  return out;
}

std::vector<ConfigNode> ConfigNode::elements() const {
  std::vector<ConfigNode> out;
  if (!m_node.IsSequence()) return out;
  for (std::size_t i = 0; i < m_node.size(); ++i) out.push_back(at(i));
  return out;
}

std::string ConfigNode::describe() const {
  if (!m_node.IsDefined()) return "nothing (the key is missing)";
  if (m_node.IsNull()) return "an empty value";
  if (m_node.IsScalar()) return "'" + m_node.Scalar() + "'";
  if (m_node.IsSequence()) return "a list of " + std::to_string(m_node.size()) + " items";
  if (m_node.IsMap()) return "a map";
  return "an unreadable value";
}

std::string ConfigNode::scalar(const std::string& expected) const {
  if (!m_node.IsScalar()) fail(expected);
  return m_node.Scalar();
}

void ConfigNode::require_map(const std::string& expected) const {
  if (!m_node.IsMap()) fail(expected);
}

void ConfigNode::require_list(const std::string& expected) const {
  if (!m_node.IsSequence()) fail(expected);
}

void ConfigNode::fail(const std::string& expected, const std::string& found) const {
  throw ConfigError(location(), m_path, expected, found);
}

namespace {
/// yaml-cpp keeps both entries of a key given twice in a map and its lookups return the first: a silent
/// "first value wins". Every map of a document is checked, and a repeated key is refused with both places.
void refuse_duplicate_keys(const YAML::Node& n, const std::string& file, const std::string& path, int depth) {
  if (depth > 256) return;  // deeper than any file of this program (and alias chains end)
  if (n.IsMap()) {
    std::map<std::string, YAML::Mark> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string();
      const std::string child = path.empty() ? key : path + "." + key;
      if (it->first.IsScalar()) {
        const auto [where, fresh] = seen.emplace(key, it->first.Mark());
        if (!fresh) {
          const YAML::Mark m = it->first.Mark();
          throw ConfigError(Location{file, m.line + 1, m.column + 1}, child,
                            fmt::format("each key once in a map (first given at {}:{}:{})", file, where->second.line + 1,
                                        where->second.column + 1),
                            "'" + key + "' again");
        }
      }
      refuse_duplicate_keys(it->second, file, child, depth + 1);
    }
  } else if (n.IsSequence()) {
    for (std::size_t k = 0; k < n.size(); ++k) refuse_duplicate_keys(n[k], file, fmt::format("{}[{}]", path, k), depth + 1);
  }
}

ConfigNode parse(const std::string& text, const std::string& name) {
  auto file = std::make_shared<const std::string>(name);
  try {
    YAML::Node root = YAML::Load(text);
    refuse_duplicate_keys(root, name, "", 0);
    return ConfigNode(root, file, "", YAML::Mark());
  } catch (const YAML::Exception& e) {
    Location loc{name, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.mark.column >= 0 ? e.mark.column + 1 : 0};
    throw ConfigError(loc, "", "valid YAML", "a syntax error (" + e.msg + ")");
  }
}
}  // namespace

ConfigNode load_yaml_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(Location{path, 0, 0}, "", "a readable file", "none at this path");
  std::stringstream buf;
  buf << in.rdbuf();
  return parse(buf.str(), path);
}

ConfigNode load_yaml_string(const std::string& text, const std::string& name) { return parse(text, name); }

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = static_cast<std::size_t>(-1);
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

void reject_unknown_keys(const ConfigNode& map, const std::vector<std::string>& allowed) {
  for (const auto& [key, value] : map.entries()) {
    const std::string k = key.yaml().IsScalar() ? key.yaml().Scalar() : std::string();
    if (std::find(allowed.begin(), allowed.end(), k) != allowed.end()) continue;
    const std::string near = closest(k, allowed);
    key.fail("a known key" + (near.empty() ? std::string() : " (did you mean '" + near + "'?)"),
             "unknown key '" + k + "'");
  }
}

std::string resolve_path(const std::string& base_file, const std::string& relative) {
  namespace fs = std::filesystem;
  const fs::path rel(relative);
  if (rel.is_absolute()) return rel.string();
  return (fs::path(base_file).parent_path() / rel).lexically_normal().string();
}

}  // namespace st::core
