#pragma once
/// Physical quantities in configuration files: "40 mm", "300 t/h", "30 rpm", "25 degC".
/// Everything inside the program is SI; a bare number is read in the documented unit of its key.
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace st::core {

/// One physical dimension with its SI unit and the unit symbols accepted for it.
struct Dimension {
  std::string_view name;     ///< e.g. "length"
  std::string_view si_unit;  ///< e.g. "m"
};

/// One accepted unit symbol: value_SI = value * factor + offset.
struct UnitSymbol {
  std::string_view dimension;  ///< dimension name
  std::string_view symbol;     ///< as written in a file, e.g. "t/h"
  double factor;               ///< SI per unit
  double offset;               ///< SI offset (temperatures only)
};

/// Thrown when a value's unit or number cannot be read; the config layer adds the location.
class UnitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// All dimensions known to the program.
const std::vector<Dimension>& dimensions();
/// All unit symbols known to the program.
const std::vector<UnitSymbol>& unit_symbols();
/// The symbol record for `symbol` in `dimension`; throws UnitError listing the valid symbols.
const UnitSymbol& find_unit(std::string_view dimension, std::string_view symbol);
/// Symbols accepted for a dimension, comma separated (for messages and the schema listing).
std::string accepted_units(std::string_view dimension);

/// Parses "number [unit]" into SI. A bare number is read in `default_unit` (a symbol of `dimension`).
double parse_quantity(std::string_view text, std::string_view dimension, std::string_view default_unit);
/// Converts an SI value to `unit` of `dimension` (for printing defaults and reports).
double from_si(double value_si, std::string_view dimension, std::string_view unit);

}  // namespace st::core
