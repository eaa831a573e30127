#pragma once
/// Tear-stream methods of the steady solver, registered strategies (selector key `method` of the
/// flowsheet's `steady:` section). The solver sweeps the units in order; after each sweep it hands every
/// torn recycle stream, as the sweep used it (x) and as the sweep produced it (g(x)), to the method, which
/// returns the value the next sweep uses.
#include <memory>
#include <vector>

#include "core/registry.hpp"
#include "pbm/stream.hpp"

namespace st::plant {

class TearMethod {
 public:
  virtual ~TearMethod() = default;
  /// Forgets every history: `n_tears` torn streams follow.
  virtual void reset(std::size_t n_tears) = 0;
  /// The next value of torn stream `tear` from the value x the sweep used and the value g it produced.
  /// Must keep a stream's attribution consistent (each class's origins sum to its mass).
  virtual pbm::Stream next(std::size_t tear, const pbm::Stream& x, const pbm::Stream& g) = 0;
};

using TearRegistry = core::Registry<TearMethod>;
/// `substitution` (x <- g) and `wegstein` (bounded, per size class; the default).
const TearRegistry& tear_methods();

}  // namespace st::plant
