#pragma once
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "pbm/material.hpp"

namespace st::test {

/// Writes `text` to `name` in a per-suite temporary folder and returns its path.
inline std::string write_temp(const std::string& folder, const std::string& name, const std::string& text) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / folder;
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

inline std::string source_path(const std::string& rel) { return std::string(SINTERTWIN_SOURCE_DIR) + "/" + rel; }

/// The default plant resolves its transfer points by the DEM (`transfer_matrix: dem`); the flowsheet tests
/// use it on the analytic source: this override with Flowsheet::load ...
inline const std::vector<std::string> kAnalytic = {"transfer_matrix=analytic"};
/// ... or this text of configs/plant/default.yaml without the line (material paths as in the file).
inline std::string analytic_default_text() {
  std::ifstream in(source_path("configs/plant/default.yaml"));
  std::string text, line;
  while (std::getline(in, line))
    if (line.rfind("transfer_matrix:", 0) != 0) text += line + "\n";
  return text;
}

/// A minimal material; `function` replaces the breakage function block, `continuous` the continuous block.
inline pbm::Material material(const std::string& function = "", const std::string& continuous = "") {
  std::string y =
      "name: test\n"
      "breakage_threshold: {passing_size: [10 mm, 100 mm], min_energy: [2 J/kg, 0.2 J/kg]}\n"
      "surfaces: {steel: 1.0, sinter_bed: 0.34, conveyor_belt: 0.92, rubber: 0.8}\n";
  y += function.empty() ? "breakage_function: {model: logistic_fines, final_fines: 0.6, turning_point: 3 J/kg/mm2, power: 1.0,"
                          " probability: {model: weibull, characteristic_energy: 60 J/kg, shape: 1.2}}\n"
                        : function;
  y += continuous;
  return pbm::Material::from_node(core::load_yaml_string(y, "test-material.yaml"));
}

/// One driver over `dir`/bad_*.yaml: each file's first line says "# expect: LINE:COL substring"; `load`
/// must throw a core::ConfigError at that line and column whose message holds the substring and the
/// file name. Returns the number of cases.
inline std::size_t check_malformed_files(const std::string& dir, const std::function<void(const std::string&)>& load) {
  std::size_t cases = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("bad_", 0) != 0 || e.path().extension() != ".yaml") continue;
    std::ifstream in(e.path());
    std::string first;
    std::getline(in, first);
    std::smatch m;
    EXPECT_TRUE(std::regex_search(first, m, std::regex("# expect: (\\d+):(\\d+) (.*)"))) << name;
    if (m.size() < 4) continue;
    ++cases;
    try {
      load(e.path().string());
      ADD_FAILURE() << name << " loaded without error";
    } catch (const core::ConfigError& err) {
      EXPECT_EQ(err.where().line, std::stoi(m[1])) << name << ": " << err.what();
      EXPECT_EQ(err.where().column, std::stoi(m[2])) << name << ": " << err.what();
      EXPECT_NE(std::string(err.what()).find(m[3].str()), std::string::npos) << name << ": " << err.what();
      EXPECT_NE(std::string(err.what()).find(name), std::string::npos) << err.what();
    }
  }
  return cases;
}

}  // namespace st::test
