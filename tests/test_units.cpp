// Every registered unit type, device, partition curve, breakage function and probability model has a
// schema with documentation, and every number in it has a unit that the unit table knows.
#include <gtest/gtest.h>

#include "core/units.hpp"
#include "pbm/breakage_function.hpp"
#include "pbm/material.hpp"
#include "plant/flowsheet.hpp"
#include "plant/partition.hpp"
#include "plant/unit.hpp"

using namespace st;

namespace {
void check(const core::Schema& s) {
  EXPECT_FALSE(s.doc().empty()) << s.name();
  for (const auto& p : s.params()) {
    EXPECT_FALSE(p.doc.empty()) << s.name() << "." << p.key;
    if (p.kind == core::ParamSpec::Kind::number && p.default_text) {
      EXPECT_NO_THROW(core::parse_quantity(*p.default_text, p.dimension, p.unit)) << s.name() << "." << p.key;
    }
  }
}
}  // namespace

TEST(Schemas, EveryRegisteredStrategyIsDocumented) {
  std::size_t n = 0;
  for (const auto& e : plant::unit_types().entries()) { check(e.schema); ++n; }
  for (const auto& e : plant::partition_curves().entries()) { check(e.schema); ++n; }
  for (const auto& e : pbm::breakage_functions().entries()) { check(e.schema); ++n; }
  for (const auto& e : pbm::probability_models().entries()) { check(e.schema); ++n; }
  check(pbm::Material::schema());
  check(pbm::Material::continuous_schema());
  check(pbm::Material::temperature_schema());
  check(pbm::Material::threshold_schema());
  check(plant::Flowsheet::schema());
  check(plant::Flowsheet::size_classes_schema());
  check(plant::Flowsheet::economics_schema());
  check(plant::Flowsheet::steady_schema());
  check(plant::Flowsheet::dynamic_schema());
  EXPECT_GE(n, 16u);
  for (const char* t : {"sinter_plant", "screen", "cooler", "belt", "transfer", "bunker", "splitter", "mixer",
                        "blast_furnace", "return_fines"})
    EXPECT_NE(plant::unit_types().find(t), nullptr) << t;
}
