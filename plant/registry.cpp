#include "plant/units.hpp"

namespace st::plant {

const UnitRegistry& unit_types() {
  static const UnitRegistry registry = [] {
    UnitRegistry r("unit type", "type");
    register_basic_units(r);
    register_transfer_points(r);
    register_bunkers(r);
    return r;
  }();
  return registry;
}

}  // namespace st::plant
