#pragma once
/// Screen partition curves as registered strategies (selector key `partition`).
#include <memory>

#include "core/registry.hpp"

namespace st::plant {

class PartitionCurve {
 public:
  virtual ~PartitionCurve() = default;
  /// Fraction [-] of particles of size `d` [m] reporting to the oversize of a screen of `aperture` [m].
  virtual double to_oversize(double d, double aperture) const = 0;
};

using PartitionRegistry = core::Registry<PartitionCurve>;
const PartitionRegistry& partition_curves();

}  // namespace st::plant
