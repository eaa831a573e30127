#pragma once
/// Parameter schemas: each flowsheet unit, breakage function and material section declares its keys
/// (key, default, unit, bounds, one line of documentation), reads and validates them with one call,
/// and `sintertwin schema` prints them all.
#include <limits>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "core/config.hpp"

namespace st::core {

/// One declared key.
struct ParamSpec {
  enum class Kind { number, integer, flag, text, choice, number_list, node };
  std::string key;                      ///< YAML key
  Kind kind = Kind::number;             ///< value type
  std::string dimension;                ///< for numbers: physical dimension (see units.hpp)
  std::string unit;                     ///< documented unit of a bare number
  std::optional<std::string> default_text;  ///< default as written in a file; empty = required
  double min = -std::numeric_limits<double>::infinity();  ///< lower bound, in the documented unit
  double max = std::numeric_limits<double>::infinity();   ///< upper bound, in the documented unit
  std::vector<std::string> choices;     ///< for choice
  std::string doc;                      ///< one line of documentation
  bool required() const { return !default_text.has_value(); }
  std::string kind_name() const;
};

/// An ordered set of ParamSpecs with a name and a one-line description.
class Schema {
 public:
  Schema() = default;
  Schema(std::string name, std::string doc) : m_name(std::move(name)), m_doc(std::move(doc)) {}

  /// A number with a unit; `def` in the documented unit (nullopt: required).
  Schema& number(std::string key, std::string dimension, std::string unit, std::optional<double> def,
                 double min, double max, std::string doc);
  /// A whole number.
  Schema& integer(std::string key, std::optional<long> def, long min, long max, std::string doc);
  /// A boolean.
  Schema& flag(std::string key, bool def, std::string doc);
  /// Free text (names, file paths); `def` nullopt: required, "" allowed as default.
  Schema& text(std::string key, std::optional<std::string> def, std::string doc);
  /// One of a fixed list of words (the registry of strategies supplies the list).
  Schema& choice(std::string key, std::vector<std::string> choices, std::optional<std::string> def,
                 std::string doc);
  /// A list of numbers with a unit.
  Schema& number_list(std::string key, std::string dimension, std::string unit, bool required,
                      double min, double max, std::string doc);
  /// A sub-structure that the owner reads itself (schedules, PSD maps, nested strategies).
  Schema& node(std::string key, bool required, std::string doc);
  /// Appends every key of another schema (shared blocks, e.g. the screen keys of a blast furnace).
  Schema& include(const Schema& other);

  const std::string& name() const { return m_name; }
  const std::string& doc() const { return m_doc; }
  const std::vector<ParamSpec>& params() const { return m_params; }
  const ParamSpec* find(const std::string& key) const;
  std::vector<std::string> keys() const;
  /// Prints the schema as an aligned table: key, type, default, unit, bounds, doc.
  void print(std::ostream& out) const;

 private:
  std::string m_name;
  std::string m_doc;
  std::vector<ParamSpec> m_params;
};

/// Values read through a Schema: SI numbers, located so that later checks can still point at the file.
class Params {
 public:
  double number(const std::string& key) const;               ///< SI value
  long integer(const std::string& key) const;
  bool flag(const std::string& key) const;
  const std::string& text(const std::string& key) const;     ///< text and choice
  const std::vector<double>& number_list(const std::string& key) const;  ///< SI values
  /// The node of a key (undefined when absent); for node-kind keys and for located follow-up errors.
  const ConfigNode& node(const std::string& key) const;
  /// True when the key was written in the file (not defaulted).
  bool given(const std::string& key) const;
  /// The map the values were read from.
  const ConfigNode& source() const { return m_source; }

 private:
  friend Params read_params(const ConfigNode&, const Schema&, const std::vector<std::string>&);
  ConfigNode m_source;
  std::map<std::string, double> m_numbers;
  std::map<std::string, std::string> m_texts;
  std::map<std::string, std::vector<double>> m_lists;
  std::map<std::string, ConfigNode> m_nodes;
  std::map<std::string, bool> m_given;
};

/// Reads `map` against `schema`: rejects unknown keys (naming the closest valid one), fills defaults,
/// converts units, checks bounds and choices. `extra_keys` are allowed and left to the caller.
Params read_params(const ConfigNode& map, const Schema& schema, const std::vector<std::string>& extra_keys = {});

/// Reads one quantity from a node (scalar number or "number unit").
double read_quantity(const ConfigNode& node, const std::string& dimension, const std::string& unit);

}  // namespace st::core
