// Units, located configuration errors, schemas and atomic output.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <tuple>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/schema.hpp"
#include "core/units.hpp"

using namespace st::core;

struct QuantityCase {
  const char* text;
  const char* dimension;
  const char* unit;
  double si;
};

class Quantities : public ::testing::TestWithParam<QuantityCase> {};

TEST_P(Quantities, ParseToSi) {
  const auto& c = GetParam();
  EXPECT_NEAR(parse_quantity(c.text, c.dimension, c.unit), c.si, 1e-12 * std::max(1.0, std::abs(c.si))) << c.text;
}

INSTANTIATE_TEST_SUITE_P(
    Units, Quantities,
    ::testing::Values(QuantityCase{"40 mm", "length", "m", 0.04}, QuantityCase{"1.6 m", "length", "mm", 1.6},
                      QuantityCase{"1.6", "length", "mm", 0.0016}, QuantityCase{"300 t/h", "mass_flow", "t/h", 300.0 / 3.6},
                      QuantityCase{"300", "mass_flow", "t/h", 300.0 / 3.6},
                      QuantityCase{"30 rpm", "rotational_speed", "rpm", M_PI},
                      QuantityCase{"25 degC", "temperature", "degC", 298.15}, QuantityCase{"25", "temperature", "degC", 298.15},
                      QuantityCase{"300 K", "temperature", "degC", 300.0}, QuantityCase{"6 %", "fraction", "", 0.06},
                      QuantityCase{"2265 MJ/t", "specific_energy", "J/kg", 2.265e6},
                      QuantityCase{"20 EUR/t", "cost_per_mass", "EUR/t", 0.02}, QuantityCase{"8000 h", "time", "h", 2.88e7},
                      QuantityCase{"1e-3 1/s", "rate", "1/s", 1e-3}, QuantityCase{"0.5 J/kg/mm2", "scaled_energy", "J/kg/mm2", 5e5}));

TEST(Quantities, BadUnitNamesTheAcceptedOnes) {
  try {
    parse_quantity("40 furlongs", "length", "m");
    FAIL() << "no error";
  } catch (const UnitError& e) {
    EXPECT_NE(std::string(e.what()).find("mm"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_quantity("abc", "length", "m"), UnitError);
  EXPECT_THROW(parse_quantity("", "length", "m"), UnitError);
  // decimal numbers only (strtod reads hexadecimal, inf and nan)
  for (const char* t : {"0x10 mm", "-0X1p3", "inf", "nan m", "infinity", "+", "- 3 m"}) EXPECT_THROW(parse_quantity(t, "length", "m"), UnitError) << t;
  EXPECT_DOUBLE_EQ(parse_quantity("-.5 m", "length", "m"), -0.5);
  EXPECT_DOUBLE_EQ(parse_quantity("+1e-3 m", "length", "m"), 1e-3);
  EXPECT_DOUBLE_EQ(parse_quantity("0.010 m", "length", "mm"), 0.01);
}

// yaml-cpp keeps both entries of a repeated key and returns the first: refused in every map of every file
TEST(Config, DuplicateKeysAreRefusedWithBothLocations) {
  EXPECT_NO_THROW(load_yaml_string("a: 1\nb: {c: 2, d: [ {e: 1}, {e: 2} ]}\n", "ok.yaml"));
  for (const auto& [text, where, path] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"mass_flow: 300 t/h\nmass_flow: 200 t/h\n", "dup.yaml:2:1", "mass_flow"},
           {"units:\n  - {name: a, feed: b, feed: c}\n", "dup.yaml:2:24", "units[0].feed"},
           {"x:\n  y:\n    z: 1\n    z: 2\n", "dup.yaml:4:5", "x.y.z"}}) {
    try {
      load_yaml_string(text, "dup.yaml");
      FAIL() << "accepted: " << text;
    } catch (const ConfigError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(where), std::string::npos) << m;
      EXPECT_EQ(e.key_path(), path) << m;
      EXPECT_NE(m.find("first given at dup.yaml:"), std::string::npos) << m;
    }
  }
}

TEST(Config, UnknownKeyNamesClosestAndLocation) {
  const auto root = load_yaml_string("a: 1\nb:\n  drop_heigth: 3 m\n", "mem.yaml");
  const Schema s = Schema("s", "test").number("drop_height", "length", "m", 1.0, 0.0, 10.0, "drop");
  try {
    read_params(root.child("b"), s);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.where().line, 3);
    EXPECT_EQ(e.where().column, 3);
    EXPECT_EQ(e.key_path(), "b.drop_heigth");
    EXPECT_NE(m.find("did you mean 'drop_height'"), std::string::npos) << m;
    EXPECT_NE(m.find("mem.yaml:3:3"), std::string::npos) << m;
  }
}

TEST(Config, BoundsAndTypesAreLocated) {
  const auto root = load_yaml_string("x: 300 m\ny: abc\n", "mem.yaml");
  const Schema s = Schema("s", "t").number("x", "length", "m", 1.0, 0.0, 100.0, "x").number("y", "length", "m", 1.0, 0.0, 100.0, "y");
  try {
    read_params(root, s);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().line, 1);
    EXPECT_EQ(e.key_path(), "x");
    EXPECT_NE(std::string(e.what()).find("[0, 100] m"), std::string::npos) << e.what();
  }
  const auto root2 = load_yaml_string("x: 3 m\ny: abc\n", "mem.yaml");
  try {
    read_params(root2, s);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().line, 2);
    EXPECT_NE(std::string(e.what()).find("'abc'"), std::string::npos) << e.what();
  }
}

TEST(Config, MissingRequiredKeyAndDefaults) {
  const Schema s = Schema("s", "t").number("need", "length", "m", std::nullopt, 0.0, 1.0, "needed").number("opt", "length", "mm", 40.0, 0.0, 100.0, "opt");
  const auto root = load_yaml_string("other: 1\n", "m.yaml");
  EXPECT_THROW(read_params(root, s, {"other"}), ConfigError);
  const auto ok = load_yaml_string("need: 0.5\n", "m.yaml");
  const Params p = read_params(ok, s);
  EXPECT_DOUBLE_EQ(p.number("need"), 0.5);
  EXPECT_DOUBLE_EQ(p.number("opt"), 0.04);
  EXPECT_FALSE(p.given("opt"));
}

TEST(Config, SyntaxErrorIsLocated) {
  try {
    load_yaml_string("a: [1, 2\nb: 3\n", "bad.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_GT(e.where().line, 0);
    EXPECT_NE(std::string(e.what()).find("bad.yaml:"), std::string::npos);
  }
}

TEST(Config, ClosestAndEditDistance) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(closest("belt_speed", {"speed", "length", "belt_sped"}), "belt_sped");
}

// a failed open names the OS's reason
TEST(AtomicFile, OpenFailureNamesTheReason) {
  const auto file = std::filesystem::temp_directory_path() / "sintertwin_atomic_plain_file";
  { std::ofstream(file) << "x"; }
  try {
    write_file_atomically((file / "out.csv").string(), [](std::ostream& o) { o << "x"; });
    FAIL() << "wrote below a plain file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("Not a directory"), std::string::npos) << e.what();
  }
}

TEST(AtomicFile, FilesWrittenAsOneLeaveNoneBehindOnFailure) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "sintertwin_atomic_group";
  fs::remove_all(dir);
  // the second of three files fails: neither the first nor the third appears
  using Files = std::vector<std::pair<std::string, std::function<void(std::ostream&)>>>;
  Files files = {{(dir / "a.yaml").string(), [](std::ostream& o) { o << "a\n"; }},
                 {(dir / "b.html").string(), [](std::ostream&) { throw std::runtime_error("boom"); }},
                 {(dir / "c.csv").string(), [](std::ostream& o) { o << "c\n"; }}};
  EXPECT_THROW(st::core::write_files_atomically(files), std::runtime_error);
  EXPECT_TRUE(fs::is_empty(dir));
  files[1].second = [](std::ostream& o) { o << "b\n"; };
  st::core::write_files_atomically(files);
  for (const char* f : {"a.yaml", "b.html", "c.csv"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  // a staged output: nothing in the output directory until commit, nothing anywhere without it
  const fs::path out = dir / "run";
  {
    st::core::StagedOutput staged(out.string());
    write_file_atomically(staged.path("forecast.csv"), [](std::ostream& o) { o << "x\n"; });
    EXPECT_FALSE(fs::exists(out));
  }  // a failure before the commit: the destructor drops the stage
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().filename().string().find("staging"), std::string::npos);
  {
    st::core::StagedOutput staged(out.string());
    write_file_atomically(staged.path("forecast.csv"), [](std::ostream& o) { o << "x\n"; });
    write_file_atomically(staged.path("report.html"), [](std::ostream& o) { o << "y\n"; });
    staged.commit();
  }
  EXPECT_TRUE(fs::exists(out / "forecast.csv"));
  EXPECT_TRUE(fs::exists(out / "report.html"));
  fs::remove_all(dir);
}

TEST(AtomicFile, FailedWriteLeavesNothing) {
  const auto dir = std::filesystem::temp_directory_path() / "sintertwin_atomic_test";
  std::filesystem::remove_all(dir);
  const std::string path = (dir / "out.csv").string();
  EXPECT_THROW(write_file_atomically(path, [](std::ostream& o) {
                 o << "half";
                 throw std::runtime_error("boom");
               }),
               std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  write_file_atomically(path, [](std::ostream& o) { o << "whole\n"; });
  std::ifstream in(path);
  std::string s;
  std::getline(in, s);
  EXPECT_EQ(s, "whole");
  std::filesystem::remove_all(dir);
}
