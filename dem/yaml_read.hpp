#pragma once
/// What the scenario readers (shapes, walls, factories, scenario) share: a point or vector key [x, y, z].
#include <fmt/format.h>

#include <limits>
#include <string>

#include "core/schema.hpp"
#include "dem/geometry.hpp"

namespace st::dem::yaml {

inline constexpr double inf = std::numeric_limits<double>::infinity();

/// The three values of list key `key`, or `def` when it is absent; a located error for another count.
inline Vec3 vec3(const core::Params& p, const std::string& key, const Vec3& def = Vec3::Zero()) {
  if (!p.given(key)) return def;
  const auto& v = p.number_list(key);
  if (v.size() != 3) p.node(key).fail("three values [x, y, z]", fmt::format("{} values", v.size()));
  return Vec3(v[0], v[1], v[2]);
}

}  // namespace st::dem::yaml
