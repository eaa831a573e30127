#include "core/schema.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/units.hpp"

namespace st::core {

std::string ParamSpec::kind_name() const {
  switch (kind) {
    case Kind::number: return dimension;
    case Kind::integer: return "integer";
    case Kind::flag: return "bool";
    case Kind::text: return "text";
    case Kind::choice: return "choice";
    case Kind::number_list: return "list of " + dimension;
    case Kind::node: return "map/list";
  }
  return "?";
}

namespace {
std::string fmt_num(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{:g}", v);
}
}  // namespace

Schema& Schema::number(std::string key, std::string dimension, std::string unit, std::optional<double> def,
                       double min, double max, std::string doc) {
  ParamSpec p;
  p.key = std::move(key);
  p.kind = ParamSpec::Kind::number;
  (void)find_unit(dimension, unit);  // a schema with a wrong unit is a programming error: fail at start-up
  p.dimension = std::move(dimension);
  p.unit = std::move(unit);
  if (def) p.default_text = fmt_num(*def) + (p.unit.empty() ? "" : " " + p.unit);
  p.min = min;
  p.max = max;
  p.doc = std::move(doc);
  m_params.push_back(std::move(p));
  return *this;
}

Schema& Schema::integer(std::string key, std::optional<long> def, long min, long max, std::string doc) {
  ParamSpec p;
  p.key = std::move(key);
  p.kind = ParamSpec::Kind::integer;
  if (def) p.default_text = std::to_string(*def);
  p.min = static_cast<double>(min);
  p.max = static_cast<double>(max);
  p.doc = std::move(doc);
  m_params.push_back(std::move(p));
  return *this;
}

Schema& Schema::flag(std::string key, bool def, std::string doc) {
  ParamSpec p;
  p.key = std::move(key);
  p.kind = ParamSpec::Kind::flag;
  p.default_text = def ? "true" : "false";
  p.doc = std::move(doc);
  m_params.push_back(std::move(p));
  return *this;
}

Schema& Schema::text(std::string key, std::optional<std::string> def, std::string doc) {
  ParamSpec p;
  p.key = std::move(key);
  p.kind = ParamSpec::Kind::text;
  p.default_text = std::move(def);
  p.doc = std::move(doc);
  m_params.push_back(std::move(p));
  return *this;
}

Schema& Schema::choice(std::string key, std::vector<std::string> choices, std::optional<std::string> def,
                       std::string doc) {
  ParamSpec p;
  p.key = std::move(key);
  p.kind = ParamSpec::Kind::choice;
  p.choices = std::move(choices);
  p.default_text = std::move(def);
  p.doc = std::move(doc);
  m_params.push_back(std::move(p));
  return *this;
}

Schema& Schema::number_list(std::string key, std::string dimension, std::string unit, bool required, double min,
                            double max, std::string doc) {
  ParamSpec p;
  p.key = std::move(key);
  p.kind = ParamSpec::Kind::number_list;
  (void)find_unit(dimension, unit);
  p.dimension = std::move(dimension);
  p.unit = std::move(unit);
  if (!required) p.default_text = "[]";
  p.min = min;
  p.max = max;
  p.doc = std::move(doc);
  m_params.push_back(std::move(p));
  return *this;
}

Schema& Schema::node(std::string key, bool required, std::string doc) {
  ParamSpec p;
  p.key = std::move(key);
  p.kind = ParamSpec::Kind::node;
  if (!required) p.default_text = "(none)";
  p.doc = std::move(doc);
  m_params.push_back(std::move(p));
  return *this;
}

Schema& Schema::include(const Schema& other) {
  for (const auto& p : other.params()) m_params.push_back(p);
  return *this;
}

const ParamSpec* Schema::find(const std::string& key) const {
  for (const auto& p : m_params)
    if (p.key == key) return &p;
  return nullptr;
}

std::vector<std::string> Schema::keys() const {
  std::vector<std::string> out;
  for (const auto& p : m_params) out.push_back(p.key);
  return out;
}

void Schema::print(std::ostream& out) const {
  out << m_name << ": " << m_doc << "\n";
  std::size_t wk = 3, wt = 4, wd = 7;
  for (const auto& p : m_params) {
    wk = std::max(wk, p.key.size());
    wt = std::max(wt, p.kind_name().size());
    wd = std::max(wd, p.default_text.value_or("required").size());
  }
  for (const auto& p : m_params) {
    std::string bounds;
    if (p.kind == ParamSpec::Kind::choice) {
      for (const auto& c : p.choices) bounds += (bounds.empty() ? "" : "|") + c;
    } else if (p.kind == ParamSpec::Kind::number || p.kind == ParamSpec::Kind::integer ||
               p.kind == ParamSpec::Kind::number_list) {
      if (!std::isinf(p.min) || !std::isinf(p.max)) bounds = "[" + fmt_num(p.min) + ", " + fmt_num(p.max) + "]";
    }
    out << fmt::format("  {:<{}}  {:<{}}  {:<{}}  {:<6}  {:<16}  {}\n", p.key, wk, p.kind_name(), wt,
                       p.default_text.value_or("required"), wd, p.unit, bounds, p.doc);
  }
}

double read_quantity(const ConfigNode& node, const std::string& dimension, const std::string& unit) {
  const std::string expected = "a " + dimension + " (a number in " + (unit.empty() ? "1" : unit) +
                               ", or a number with one of: " + accepted_units(dimension) + ")";
  if (!node.is_scalar()) node.fail(expected);
  try {
    return parse_quantity(node.scalar(), dimension, unit);
  } catch (const UnitError& e) {
    node.fail(expected, "'" + node.scalar() + "' (" + e.what() + ")");
  }
}

namespace {
void check_bounds(const ConfigNode& node, const ParamSpec& p, double si) {
  // Bounds are declared in the documented unit.
  const double v = (p.kind == ParamSpec::Kind::integer) ? si : from_si(si, p.dimension, p.unit);
  if (v < p.min || v > p.max) {
    node.fail(fmt::format("a value in [{}, {}]{}", fmt_num(p.min), fmt_num(p.max), p.unit.empty() ? "" : " " + p.unit),
              fmt::format("'{}' ({} {})", node.scalar(), fmt_num(v), p.unit));
  }
}

bool parse_bool(const ConfigNode& node) {
  const std::string s = node.scalar("true or false");
  if (s == "true" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "no" || s == "off") return false;
  node.fail("true or false");
}
}  // namespace

Params read_params(const ConfigNode& map, const Schema& schema, const std::vector<std::string>& extra_keys) {
  Params out;
  out.m_source = map;
  if (map.defined()) {
    map.require_map("a map with the keys of '" + schema.name() + "'");
    std::vector<std::string> allowed = schema.keys();
    allowed.insert(allowed.end(), extra_keys.begin(), extra_keys.end());
    reject_unknown_keys(map, allowed);
  }
  for (const auto& p : schema.params()) {
    ConfigNode node = map.child(p.key);
    const bool given = node.defined();
    out.m_given[p.key] = given;
    out.m_nodes[p.key] = node;
    if (!given && p.required()) node.fail("the required key '" + p.key + "' (" + p.doc + ")", "it is missing");
    switch (p.kind) {
      case ParamSpec::Kind::number: {
        if (given) {
          const double si = read_quantity(node, p.dimension, p.unit);
          check_bounds(node, p, si);
          out.m_numbers[p.key] = si;
        } else {
          out.m_numbers[p.key] = parse_quantity(*p.default_text, p.dimension, p.unit);
        }
        break;
      }
      case ParamSpec::Kind::integer: {
        if (given) {
          const std::string s = node.scalar("a whole number");
          char* end = nullptr;
          const long v = std::strtol(s.c_str(), &end, 10);
          if (end == s.c_str() || *end != '\0') node.fail("a whole number");
          check_bounds(node, p, static_cast<double>(v));
          out.m_numbers[p.key] = static_cast<double>(v);
        } else {
          out.m_numbers[p.key] = std::stod(*p.default_text);
        }
        break;
      }
      case ParamSpec::Kind::flag:
        out.m_numbers[p.key] = (given ? parse_bool(node) : *p.default_text == "true") ? 1.0 : 0.0;
        break;
      case ParamSpec::Kind::text:
        out.m_texts[p.key] = given ? node.scalar("a text value") : *p.default_text;
        break;
      case ParamSpec::Kind::choice: {
        const std::string s = given ? node.scalar("one of the listed words") : *p.default_text;
        if (std::find(p.choices.begin(), p.choices.end(), s) == p.choices.end()) {
          std::string all;
          for (const auto& c : p.choices) all += (all.empty() ? "" : ", ") + c;
          node.fail("one of: " + all + " (closest: '" + closest(s, p.choices) + "')", "'" + s + "'");
        }
        out.m_texts[p.key] = s;
        break;
      }
      case ParamSpec::Kind::number_list: {
        std::vector<double> values;
        if (given) {
          node.require_list("a list of " + p.dimension + " values");
          for (const auto& e : node.elements()) {
            const double si = read_quantity(e, p.dimension, p.unit);
            check_bounds(e, p, si);
            values.push_back(si);
          }
        }
        out.m_lists[p.key] = std::move(values);
        break;
      }
      case ParamSpec::Kind::node:
        break;
    }
  }
  return out;
}

namespace {
[[noreturn]] void missing(const std::string& key) {
  throw std::logic_error("parameter '" + key + "' is not declared in the schema it was read with");
}
}  // namespace

double Params::number(const std::string& key) const {
  auto it = m_numbers.find(key);
  if (it == m_numbers.end()) missing(key);
  return it->second;
}
long Params::integer(const std::string& key) const { return static_cast<long>(number(key)); }
bool Params::flag(const std::string& key) const { return number(key) != 0.0; }
const std::string& Params::text(const std::string& key) const {
  auto it = m_texts.find(key);
  if (it == m_texts.end()) missing(key);
  return it->second;
}
const std::vector<double>& Params::number_list(const std::string& key) const {
  auto it = m_lists.find(key);
  if (it == m_lists.end()) missing(key);
  return it->second;
}
const ConfigNode& Params::node(const std::string& key) const {
  auto it = m_nodes.find(key);
  if (it == m_nodes.end()) missing(key);
  return it->second;
}
bool Params::given(const std::string& key) const {
  auto it = m_given.find(key);
  return it != m_given.end() && it->second;
}

}  // namespace st::core
