#pragma once
/// Internal declarations shared by the unit implementations and the flowsheet.
#include "plant/unit.hpp"

namespace st::plant {

void register_basic_units(UnitRegistry& r);
void register_transfer_points(UnitRegistry& r);
void register_bunkers(UnitRegistry& r);

/// Reads a PSD map {passing size: fraction} over the flowsheet classes (normalised to sum 1).
Eigen::VectorXd read_psd(const core::ConfigNode& node, const pbm::SizeClasses& classes);


}  // namespace st::plant
