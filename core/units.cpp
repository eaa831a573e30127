#include "core/units.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace st::core {

const std::vector<Dimension>& dimensions() {
  static const std::vector<Dimension> dims = {
      {"dimensionless", "1"},  {"fraction", "1"},         {"length", "m"},
      {"area", "m2"},          {"mass", "kg"},            {"time", "s"},
      {"mass_flow", "kg/s"},   {"speed", "m/s"},          {"rotational_speed", "rad/s"},
      {"temperature", "K"},    {"density", "kg/m3"},      {"specific_energy", "J/kg"},
      {"scaled_energy", "J/kg/m2"}, {"cost_per_mass", "EUR/kg"}, {"angle", "rad"},
      {"rate", "1/s"},         {"acceleration", "m/s2"},  {"energy", "J"},
      {"per_kelvin", "1/K"}, {"breakage_parameter", "kg/J/m"}, {"pressure", "Pa"},
      {"energy_per_area", "J/m2"}, {"force_per_speed", "N s/m"}, {"force", "N"},
  };
  return dims;
}

const std::vector<UnitSymbol>& unit_symbols() {
  constexpr double pi = 3.14159265358979323846;
  static const std::vector<UnitSymbol> units = {
      {"dimensionless", "", 1.0, 0.0},
      {"dimensionless", "-", 1.0, 0.0},
      {"fraction", "", 1.0, 0.0},
      {"fraction", "-", 1.0, 0.0},
      {"fraction", "%", 0.01, 0.0},
      {"length", "m", 1.0, 0.0},
      {"length", "mm", 1e-3, 0.0},
      {"length", "cm", 1e-2, 0.0},
      {"length", "km", 1e3, 0.0},
      {"area", "m2", 1.0, 0.0},
      {"area", "m^2", 1.0, 0.0},
      {"mass", "kg", 1.0, 0.0},
      {"mass", "g", 1e-3, 0.0},
      {"mass", "t", 1e3, 0.0},
      {"time", "s", 1.0, 0.0},
      {"time", "ms", 1e-3, 0.0},
      {"time", "us", 1e-6, 0.0},
      {"time", "min", 60.0, 0.0},
      {"time", "h", 3600.0, 0.0},
      {"time", "d", 86400.0, 0.0},
      {"time", "a", 8760.0 * 3600.0, 0.0},
      {"mass_flow", "kg/s", 1.0, 0.0},
      {"mass_flow", "kg/h", 1.0 / 3600.0, 0.0},
      {"mass_flow", "t/h", 1000.0 / 3600.0, 0.0},
      {"mass_flow", "t/d", 1000.0 / 86400.0, 0.0},
      {"speed", "m/s", 1.0, 0.0},
      {"speed", "m/min", 1.0 / 60.0, 0.0},
      {"speed", "km/h", 1.0 / 3.6, 0.0},
      {"rotational_speed", "rad/s", 1.0, 0.0},
      {"rotational_speed", "rpm", 2.0 * pi / 60.0, 0.0},
      {"rotational_speed", "1/min", 2.0 * pi / 60.0, 0.0},
      {"rotational_speed", "Hz", 2.0 * pi, 0.0},
      {"temperature", "K", 1.0, 0.0},
      {"temperature", "degC", 1.0, 273.15},
      {"temperature", "C", 1.0, 273.15},
      {"density", "kg/m3", 1.0, 0.0},
      {"density", "kg/m^3", 1.0, 0.0},
      {"density", "t/m3", 1000.0, 0.0},
      {"density", "g/cm3", 1000.0, 0.0},
      {"energy_per_area", "J/m2", 1.0, 0.0},
      {"energy_per_area", "J/m^2", 1.0, 0.0},
      {"energy_per_area", "N/m", 1.0, 0.0},
      {"force_per_speed", "N s/m", 1.0, 0.0},
      {"force_per_speed", "Ns/m", 1.0, 0.0},
      {"force_per_speed", "kg/s", 1.0, 0.0},
      {"force", "N", 1.0, 0.0},
      {"force", "kN", 1e3, 0.0},
      {"specific_energy", "J/kg", 1.0, 0.0},
      {"specific_energy", "kJ/kg", 1e3, 0.0},
      {"specific_energy", "MJ/t", 1e3, 0.0},
      {"specific_energy", "GJ/t", 1e6, 0.0},
      {"specific_energy", "kWh/t", 3600.0, 0.0},
      {"scaled_energy", "J/kg/m2", 1.0, 0.0},
      {"scaled_energy", "J/kg/mm2", 1e6, 0.0},
      {"cost_per_mass", "EUR/kg", 1.0, 0.0},
      {"cost_per_mass", "EUR/t", 1e-3, 0.0},
      {"angle", "rad", 1.0, 0.0},
      {"angle", "deg", pi / 180.0, 0.0},
      {"rate", "1/s", 1.0, 0.0},
      {"rate", "1/min", 1.0 / 60.0, 0.0},
      {"rate", "1/h", 1.0 / 3600.0, 0.0},
      {"acceleration", "m/s2", 1.0, 0.0},
      {"acceleration", "m/s^2", 1.0, 0.0},
      {"energy", "J", 1.0, 0.0},
      {"energy", "kJ", 1e3, 0.0},
      {"per_kelvin", "1/K", 1.0, 0.0},
      {"breakage_parameter", "kg/J/m", 1.0, 0.0},
      {"breakage_parameter", "kg/J/mm", 1e3, 0.0},
      {"pressure", "Pa", 1.0, 0.0},
      {"pressure", "kPa", 1e3, 0.0},
      {"pressure", "MPa", 1e6, 0.0},
      {"pressure", "bar", 1e5, 0.0},
  };
  return units;
}

std::string accepted_units(std::string_view dimension) {
  std::string out;
  for (const auto& u : unit_symbols()) {
    if (u.dimension != dimension || u.symbol.empty()) continue;
    if (!out.empty()) out += ", ";
    out += u.symbol;
  }
  return out.empty() ? std::string("(none, a bare number)") : out;
}

const UnitSymbol& find_unit(std::string_view dimension, std::string_view symbol) {
  for (const auto& u : unit_symbols())
    if (u.dimension == dimension && u.symbol == symbol) return u;
  throw UnitError("unit '" + std::string(symbol) + "' is not a unit of " + std::string(dimension) +
                  " (accepted: " + accepted_units(dimension) + ")");
}

double parse_quantity(std::string_view text, std::string_view dimension, std::string_view default_unit) {
  std::string s(text);
  // trim
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) throw UnitError("empty value where a number was expected");
  s = s.substr(first, s.find_last_not_of(" \t") - first + 1);
  // a decimal number only: strtod also reads hexadecimal ("0x10 mm" would be 16 mm), "inf" and "nan"
  {
    std::size_t k = s[0] == '+' || s[0] == '-' ? 1 : 0;
    if (k >= s.size() || !(std::isdigit(static_cast<unsigned char>(s[k])) || s[k] == '.') ||
        (s.size() > k + 1 && s[k] == '0' && (s[k + 1] == 'x' || s[k + 1] == 'X')))
      throw UnitError("'" + s + "' is not a number");
  }
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(s.c_str(), &end);
  if (end == s.c_str()) throw UnitError("'" + s + "' is not a number");
  if (errno == ERANGE || !std::isfinite(value)) throw UnitError("'" + s + "' is out of range");
  std::string unit(end);
  const auto u0 = unit.find_first_not_of(" \t");
  unit = (u0 == std::string::npos) ? std::string() : unit.substr(u0);
  if (unit.empty()) {
    const auto& u = find_unit(dimension, default_unit);
    return value * u.factor + u.offset;
  }
  const auto& u = find_unit(dimension, unit);
  return value * u.factor + u.offset;
}

double from_si(double value_si, std::string_view dimension, std::string_view unit) {
  const auto& u = find_unit(dimension, unit);
  return (value_si - u.offset) / u.factor;
}

}  // namespace st::core
