#pragma once
/// A registry of named strategies (breakage functions, probability models, screen partition curves,
/// transfer devices): each entry owns its Schema and a factory. Built by explicit registration calls,
/// not by macros or static initialisers; looked up once at configuration time, never in inner loops.
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/schema.hpp"

namespace st::core {

template <class Interface, class... Extra>
class Registry {
 public:
  using Factory = std::function<std::unique_ptr<Interface>(const Params&, const ConfigNode&, Extra...)>;
  struct Entry {
    std::string name;
    Schema schema;
    Factory make;
  };

  /// `default_name`: the strategy used when the key is absent (empty: the key is required).
  explicit Registry(std::string what, std::string selector_key = "model", std::string default_name = "")
      : m_what(std::move(what)), m_key(std::move(selector_key)), m_default(std::move(default_name)) {}

  void add(std::string name, Schema schema, Factory make) {
    for (const auto& e : m_entries)
      if (e.name == name) throw std::logic_error(m_what + " '" + name + "' registered twice");
    m_entries.push_back(Entry{std::move(name), std::move(schema), std::move(make)});
  }

  /// Registers `name`, or replaces its schema and factory when it is registered already (a program that
  /// re-registers a strategy with new settings).
  void add_or_replace(std::string name, Schema schema, Factory make) {
    for (auto& e : m_entries)
      if (e.name == name) {
        e.schema = std::move(schema);
        e.make = std::move(make);
        return;
      }
    m_entries.push_back(Entry{std::move(name), std::move(schema), std::move(make)});
  }

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : m_entries) out.push_back(e.name);
    return out;
  }
  const std::vector<Entry>& entries() const { return m_entries; }
  const std::string& what() const { return m_what; }
  const std::string& selector_key() const { return m_key; }

  const Entry* find(const std::string& name) const {
    for (const auto& e : m_entries)
      if (e.name == name) return &e;
    return nullptr;
  }

  /// Reads `node` (a map whose selector key names the strategy, or just the name for all defaults),
  /// validates its keys against the strategy's schema and builds it. `extra_keys` are keys of the
  /// map that the caller reads itself.
  std::unique_ptr<Interface> create(const ConfigNode& node, const std::vector<std::string>& extra_keys,
                                    Extra... extra) const {
    if (!node.defined() && !m_default.empty()) {
      const Entry* e = find(m_default);
      if (!e) throw std::logic_error(m_what + ": default '" + m_default + "' is not registered");
      return e->make(read_params(ConfigNode(), e->schema), ConfigNode(), extra...);
    }
    const bool shorthand = node.is_scalar();
    if (!shorthand) node.require_map("a " + m_what + ": its name, or a map with '" + m_key + "' and its keys");
    const ConfigNode sel = shorthand ? node : node.child(m_key);
    const std::string name = sel.scalar("the name of a " + m_what + " (one of: " + joined() + ")");
    const Entry* e = find(name);
    if (!e) sel.fail("a " + m_what + " (one of: " + joined() + "; closest: '" + closest(name, names()) + "')",
                     "'" + name + "'");
    std::vector<std::string> extra_allowed = extra_keys;
    extra_allowed.push_back(m_key);
    const ConfigNode params_node = shorthand ? ConfigNode() : node;
    Params p = read_params(params_node, e->schema, extra_allowed);
    return e->make(p, params_node, extra...);
  }

  std::string joined() const {
    std::string s;
    for (const auto& e : m_entries) s += (s.empty() ? "" : ", ") + e.name;
    return s;
  }

 private:
  std::string m_what;
  std::string m_key;
  std::string m_default;
  std::vector<Entry> m_entries;
};

}  // namespace st::core
