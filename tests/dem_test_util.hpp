#pragma once
/// Helpers shared by the DEM test drivers.
#include <gtest/gtest.h>

#include <string>

#include "core/hdf5.hpp"
#include "dem/scenario.hpp"

namespace st::test {

/// Runs `s` in two halves, the second restarted from the first's results, and expects the final
/// checkpoint (ids, positions, angular momenta) to equal `full`'s bit for bit. Returns the halves'
/// summaries for case-specific checks.
inline std::pair<dem::DemRunSummary, dem::DemRunSummary> expect_restart_matches(const dem::Scenario& s, const std::string& dir,
                                                                                const core::Hdf5Reader& full,
                                                                                const std::string& name) {
  dem::Scenario half = s;
  half.duration = 0.5 * s.duration;
  const dem::DemRunSummary a = dem::run_scenario(half, dir + "/a", nullptr);
  const dem::DemRunSummary b = dem::run_scenario(half, dir + "/b", nullptr, dir + "/a/results.h5");
  core::Hdf5Reader rb(dir + "/b/results.h5");
  EXPECT_EQ(rb.u64("/checkpoint/id"), full.u64("/checkpoint/id")) << name;
  EXPECT_EQ(rb.doubles("/checkpoint/position"), full.doubles("/checkpoint/position")) << name;
  EXPECT_EQ(rb.doubles("/checkpoint/angular_momentum"), full.doubles("/checkpoint/angular_momentum")) << name;
  return {a, b};
}

}  // namespace st::test
