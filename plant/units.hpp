#pragma once
/// Internal declarations shared by the unit implementations and the flowsheet.
#include "plant/unit.hpp"

namespace st::plant {

/// Units that set a demand for the bunkers feeding them (the blast furnace).
class DemandSource {
 public:
  virtual ~DemandSource() = default;
  virtual double demand(double t) const = 0;  ///< [kg/s]
  virtual bool has_demand() const = 0;
};

void register_basic_units(UnitRegistry& r);
void register_transfer_points(UnitRegistry& r);
void register_bunkers(UnitRegistry& r);

/// Reads a PSD map {passing size: fraction} over the flowsheet classes (normalised to sum 1).
Eigen::VectorXd read_psd(const core::ConfigNode& node, const pbm::SizeClasses& classes);

/// Role queries used by reports (nullptr / 0 when the unit has no such role).
const Stream* charged_stream(const Unit& u);
const Stream* received_return_fines(const Unit& u);
double coarse_to_undersize(const Unit& u);
double belt_speed(const Unit& u);

}  // namespace st::plant
