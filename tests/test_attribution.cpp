// Attribution and the steady solver on generated flowsheets: screens whose undersize is conveyed through
// belts, transfer points and bunkers before it reaches the return fines, recycle loops (some of them through
// screens), several sinks. On every layout the return fines attributed to their origins sum to the return
// fines received; Wegstein converges where substitution needs thousands of sweeps, to the same solution;
// machine-readable outputs round-trip at full precision.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <fstream>
#include <random>
#include <sstream>

#include "plant/flowsheet.hpp"
#include "plant/forecast.hpp"
#include "test_util.hpp"

using namespace st;

namespace {
const char* kPsd = "psd: {100 mm: 9.393 %, 50 mm: 6.404 %, 40 mm: 17.033 %, 25 mm: 14.925 %, 16 mm: 17.560 %, 10 mm: 22.043 %, 6.3 mm: 12.642 %}";

/// A random valid flowsheet from one mt19937 stream: a main path from a sinter plant to a blast furnace
/// through belts, transfer points (every device), screens, bunkers and recycle loops; each screen's undersize
/// travels through degrading units (and sometimes a recycle back to the main path) to one of the sinks.
class FlowsheetGenerator {
 public:
  explicit FlowsheetGenerator(unsigned seed) : m_rng(seed) {}

  std::string make() {
    m_units.str("");
    m_n = 0;
    m_sinks.assign(1 + pick(2), {});
    std::string last = add("sinter_plant", fmt::format("mass_flow: {} t/h, temperature: {} degC, {}", 100 + 50 * pick(5),
                                                        pick(2) ? 25 : 650, kPsd), "");
    const int steps = 4 + pick(6);
    std::vector<std::string> open_mixers;  // mixers on the main path waiting for a recycle
    for (int k = 0; k < steps; ++k) {
      switch (pick(6)) {
        case 0: last = degrading(last); break;
        case 1: last = degrading(last); break;
        case 2: last = screen(last, open_mixers); break;
        case 3: {  // a recycle loop over the next units: mixer now, splitter back to it later
          const std::string mix = add("mixer", "", "[" + last + ", RECYCLE_" + std::to_string(m_n) + "]");
          open_mixers.push_back(mix);
          last = mix;
          break;
        }
        case 4:
          if (!open_mixers.empty()) last = close_recycle(last, open_mixers);
          else last = degrading(last);
          break;
        default: last = add("bunker", fmt::format("capacity: {} t, initial_level: 0.{}", 100 * (1 + pick(6)), 1 + pick(8)), last);
      }
    }
    while (!open_mixers.empty()) last = close_recycle(last, open_mixers);
    const std::string bf = add("blast_furnace", "aperture: 6.3 mm", last);
    m_sinks[pick(m_sinks.size())].push_back(bf + ".undersize");
    std::string text = test_header() + "units:\n" + m_units.str();
    for (std::size_t s = 0; s < m_sinks.size(); ++s) {
      if (m_sinks[s].empty()) continue;
      std::string feeds;
      for (const auto& f : m_sinks[s]) feeds += (feeds.empty() ? "" : ", ") + f;
      text += fmt::format("  - {{name: rf{}, type: return_fines, feed: [{}]}}\n", s, feeds);
    }
    return text;
  }
  std::size_t recycles() const { return m_recycles; }

 private:
  static std::string test_header() {
    return "name: generated\nmaterials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") + "}\n";
  }
  std::size_t pick(std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(m_rng); }
  std::string add(const std::string& type, const std::string& keys, const std::string& feed) {
    const std::string name = fmt::format("u{}_{}", m_n++, type);
    m_units << "  - {name: " << name << ", type: " << type;
    if (!feed.empty()) m_units << ", feed: " << feed;
    if (!keys.empty()) m_units << ", " << keys;
    m_units << "}\n";
    return name;
  }
  std::string degrading(const std::string& feed) {
    static const char* devices[] = {"free_drop", "{model: chute_baffle, baffle_drop: 0.8 m}", "{model: rock_box, outlet_drop: 0.6 m}",
                                    "dynamic_chute", "{model: cross_flow_turbine, rotational_speed: 30 rpm}"};
    if (pick(2)) return add("belt", fmt::format("length: {} m, speed: {} m/s", 20 + 40 * pick(8), 1.0 + 0.5 * static_cast<double>(pick(4))), feed);
    return add("transfer", fmt::format("device: {}, drop_height: {} m", devices[pick(5)], 1 + pick(5)), feed);
  }
  /// A screen on the main path; its undersize goes through 0-3 degrading units (belts, transfers, a bunker)
  /// to a sink, and sometimes part of it back to an open recycle mixer upstream.
  std::string screen(const std::string& feed, const std::vector<std::string>& open_mixers) {
    const std::string sc = add("screen", pick(2) ? "aperture: 6.3 mm" : "aperture: 8 mm, partition: {partition: whiten, sharpness: 3}", feed);
    std::string under = sc + ".undersize";
    const int path = static_cast<int>(pick(4));
    for (int k = 0; k < path; ++k)
      under = pick(4) == 0 ? add("bunker", "capacity: 50 t, initial_level: 0.3", under) : degrading(under);
    if (!open_mixers.empty() && pick(3) == 0) {
      const std::string sp = add("splitter", fmt::format("outlets: [rf, back], fractions: [{0}, {1}]", 0.5, 0.5), under);
      m_recycle_feeds[open_mixers.back()].push_back(sp + ".back");
      under = sp + ".rf";
    }
    m_sinks[pick(m_sinks.size())].push_back(under);
    return sc + ".oversize";
  }
  std::string close_recycle(const std::string& feed, std::vector<std::string>& open_mixers) {
    const double r = 0.1 + 0.1 * static_cast<double>(pick(8));
    const std::string sp = add("splitter", fmt::format("outlets: [on, back], fractions: [{}, {}]", 1.0 - r, r), feed);
    const std::string mix = open_mixers.back();
    open_mixers.pop_back();
    std::string feeds = sp + ".back";
    for (const auto& f : m_recycle_feeds[mix]) feeds += ", " + f;
    std::string all = m_units.str();
    const std::string placeholder = "RECYCLE_" + mix.substr(1, mix.find('_') - 1);
    all.replace(all.find(placeholder), placeholder.size(), feeds);
    m_units.str("");
    m_units << all;
    m_units.seekp(0, std::ios::end);
    ++m_recycles;
    return sp + ".on";
  }

  std::mt19937 m_rng;
  std::ostringstream m_units;
  std::size_t m_n = 0, m_recycles = 0;
  std::vector<std::vector<std::string>> m_sinks;
  std::map<std::string, std::vector<std::string>> m_recycle_feeds;
};

struct Solved {
  plant::Flowsheet fs;
  plant::SteadyState s;
  plant::Forecast f;
};
Solved solve(const std::string& file, const std::vector<std::string>& sets = {}) {
  plant::Flowsheet fs = plant::Flowsheet::load(file, sets);
  plant::SteadyState s = fs.solve_steady();
  plant::Forecast f = plant::make_forecast(fs, s);
  return {std::move(fs), std::move(s), std::move(f)};
}
double attributed(const plant::Forecast& f) {
  double a = 0.0;
  for (const auto& u : f.units) a += u.fines_returned + u.coarse_returned;
  return a;
}
}  // namespace

TEST(Attribution, UndersizeConveyedToTheSinkIsCountedOnce) {
  // the layout of the issue: the cold screen's undersize travels on a belt and through a transfer point to
  // the return fines; the coarse it carries breaks there. Before, the screen was credited with all the coarse it
  // misplaced and the belt and drop again with the fines made of it: the shares summed to 1.0054.
  std::string text = test::analytic_default_text();
  text.replace(text.find("../materials/"), 13, test::source_path("configs/materials/"));
  const std::string sink = "feed: [hot_screen.undersize, cold_screen.undersize, blast_furnace.undersize]";
  text.replace(text.find(sink), sink.size(), "feed: [hot_screen.undersize, rf_drop, blast_furnace.undersize]");
  text += "  - {name: rf_belt, type: belt, feed: cold_screen.undersize, length: 200 m, speed: 2 m/s}\n"
          "  - {name: rf_drop, type: transfer, feed: rf_belt, device: free_drop, drop_height: 3 m}\n";
  const Solved r = solve(test::write_temp("sintertwin_attr", "undersize_path.yaml", text));
  EXPECT_NEAR(attributed(r.f), r.f.return_fines, 1e-12 * r.f.return_fines);
  double screen_coarse = 0.0, belt = 0.0, drop = 0.0;
  for (const auto& u : r.f.units) {
    if (u.name == "cold_screen") screen_coarse = u.coarse_returned;
    if (u.name == "rf_belt") belt = u.fines_returned;
    if (u.name == "rf_drop") drop = u.fines_returned;
  }
  EXPECT_GT(belt, 0.0);
  EXPECT_GT(drop, 0.0);
  // what the screen is credited with is the coarse that reached the sink still coarse
  const std::size_t rf = r.fs.unit_index("return_fines");
  const std::size_t hot = r.fs.unit_index("hot_screen"), bf = r.fs.unit_index("blast_furnace");
  const pbm::Stream* got = r.fs.units()[rf]->received_return_fines();
  ASSERT_NE(got, nullptr);
  EXPECT_NEAR(screen_coarse, got->misplaced.row(static_cast<Eigen::Index>(r.fs.unit_index("cold_screen"))).sum(), 1e-15);
  EXPECT_NEAR(got->unmarked_coarse().sum(), 0.0, 1e-12);
  const double all_coarse = got->total() - got->fines();
  EXPECT_NEAR(all_coarse, got->misplaced.row(static_cast<Eigen::Index>(hot)).sum() + screen_coarse +
                              got->misplaced.row(static_cast<Eigen::Index>(bf)).sum(), 1e-12 * all_coarse);
}

TEST(Attribution, SumsToTheReturnFinesOnGeneratedFlowsheets) {
  std::size_t with_recycle = 0;
  for (unsigned seed = 1; seed <= 30; ++seed) {
    FlowsheetGenerator gen(seed);
    const std::string text = gen.make();
    with_recycle += gen.recycles() > 0;
    const std::string file = test::write_temp("sintertwin_attr", fmt::format("generated_{}.yaml", seed), text);
    SCOPED_TRACE(file);
    const Solved r = solve(file);
    ASSERT_GT(r.f.return_fines, 0.0);
    EXPECT_NEAR(attributed(r.f), r.f.return_fines, 1e-12 * r.f.return_fines);
    EXPECT_LT(r.f.mass_balance_error, 1e-9);
    for (const auto& e : r.s.edge) EXPECT_LT(e.attribution_error(r.fs.classes()), 1e-12 * r.f.produced);
    for (const auto& u : r.f.units) {
      EXPECT_GE(u.fines_returned, -1e-12 * r.f.produced) << u.name;
      EXPECT_GE(u.coarse_returned, -1e-12 * r.f.produced) << u.name;
    }
  }
  EXPECT_GE(with_recycle, 10u);  // the set exercises recycle loops
}

namespace {
/// src -> mix -> drop -> belt -> split (a fraction r back to the mixer) -> screen -> bf: a high-recycle plant
/// whose loop breaks and degrades the sinter, so every class of the tear stream depends on the coarser ones.
std::string high_recycle(double r, const std::string& steady) {
  return "name: high recycle\nmaterials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") + "}\n" + steady +
         "units:\n"
         "  - {name: src, type: sinter_plant, mass_flow: 300 t/h, " + std::string(kPsd) + "}\n"
         "  - {name: mix, type: mixer, feed: [src, split.back]}\n"
         "  - {name: drop, type: transfer, feed: mix, device: free_drop, drop_height: 2 m}\n"
         "  - {name: belt, type: belt, feed: drop, length: 100 m}\n" +
         fmt::format("  - {{name: split, type: splitter, feed: belt, outlets: [on, back], fractions: [{}, {}]}}\n", 1.0 - r, r) +
         "  - {name: scr, type: screen, feed: split.on, aperture: 6.3 mm}\n"
         "  - {name: bf, type: blast_furnace, feed: scr.oversize, aperture: 6.3 mm}\n"
         "  - {name: rf, type: return_fines, feed: [scr.undersize, bf.undersize]}\n";
}
}  // namespace

TEST(SteadySolver, WegsteinConvergesWhereSubstitutionNeedsThousandsOfSweeps) {
  for (double r : {0.9, 0.95, 0.98}) {
    SCOPED_TRACE(r);
    const Solved sub = solve(test::write_temp("sintertwin_attr", "sub.yaml",
                                              high_recycle(r, "steady: {max_iterations: 100000, method: substitution}\n")));
    const Solved weg = solve(test::write_temp("sintertwin_attr", "weg.yaml", high_recycle(r, "")));
    EXPECT_EQ(weg.s.solver, "wegstein");
    EXPECT_EQ(sub.s.solver, "substitution");
    EXPECT_GT(sub.s.iterations, 200);                 // measured: 217, 448, 1139
    EXPECT_LT(weg.s.iterations, sub.s.iterations / 4);  // measured: 19, 28, 36
    EXPECT_LE(weg.s.residual, 1e-10);
    // the same solution: return fines and the recycle flow to the tolerance
    EXPECT_NEAR(weg.f.return_fines, sub.f.return_fines, 1e-8 * sub.f.return_fines);
    const std::size_t split = weg.fs.unit_index("split");
    EXPECT_NEAR(weg.s.outlets[split][1].total(), sub.s.outlets[split][1].total(), 1e-8 * sub.s.outlets[split][1].total());
    EXPECT_NEAR(attributed(weg.f), weg.f.return_fines, 1e-12 * weg.f.return_fines);
    EXPECT_LT(weg.f.mass_balance_error, 1e-9);
  }
  // at 0.98 substitution needs more than the default 500 sweeps; Wegstein does not
  EXPECT_THROW(solve(test::write_temp("sintertwin_attr", "sub500.yaml", high_recycle(0.98, "steady: {method: substitution}\n"))),
               std::runtime_error);
}

TEST(SteadySolver, ANonConvergingLoopIsNamed) {
  const std::string file = test::write_temp("sintertwin_attr", "tight.yaml",
                                            high_recycle(0.98, "steady: {max_iterations: 5, method: {method: wegstein, q_min: -2}}\n"));
  try {
    solve(file);
    ADD_FAILURE() << "converged in 5 sweeps";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("mix -> drop -> belt -> split -> mix"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'wegstein'"), std::string::npos) << msg;
  }
  // a bad method is a located configuration error
  const std::string bad = test::write_temp("sintertwin_attr", "bad_method.yaml", high_recycle(0.5, "steady: {method: broyden}\n"));
  EXPECT_THROW(plant::Flowsheet::load(bad), core::ConfigError);
}

namespace {
std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}
}  // namespace

TEST(Outputs, CsvFilesRoundTripAtFullPrecision) {
  const Solved r = solve(test::source_path("configs/plant/default.yaml"), test::kAnalytic);
  const std::string dir = (std::filesystem::temp_directory_path() / "sintertwin_attr_csv").string();
  std::filesystem::create_directories(dir);
  plant::write_streams_csv(dir + "/streams.csv", r.fs, r.s);
  plant::write_forecast_csv(dir + "/forecast.csv", r.f);
  const auto streams = read_csv(dir + "/streams.csv");
  std::size_t row = 1;
  for (std::size_t u = 0; u < r.fs.units().size(); ++u)
    for (std::size_t k = 0; k < r.s.outlets[u].size(); ++k, ++row) {
      ASSERT_LT(row, streams.size());
      const pbm::Stream& st = r.s.outlets[u][k];
      EXPECT_EQ(std::stod(streams[row][3]), st.total() * 3.6);
      EXPECT_EQ(std::stod(streams[row][4]), st.fines() * 3.6);
      for (Eigen::Index i = 0; i < st.mass.size(); ++i) EXPECT_EQ(std::stod(streams[row][6 + static_cast<std::size_t>(i)]), st.mass(i) * 3.6);
    }
  const auto fc = read_csv(dir + "/forecast.csv");
  ASSERT_EQ(fc.size(), r.f.units.size() + 1);
  double returned = 0.0;
  for (std::size_t k = 0; k < r.f.units.size(); ++k) {
    EXPECT_EQ(std::stod(fc[k + 1][2]), r.f.units[k].inflow * 3.6);
    EXPECT_EQ(std::stod(fc[k + 1][5]), r.f.units[k].fines_returned * 3.6);
    returned += std::stod(fc[k + 1][5]) + std::stod(fc[k + 1][6]);
  }
  // the attribution balance checks from the file alone
  EXPECT_NEAR(returned, r.f.return_fines * 3.6, 1e-12 * r.f.return_fines * 3.6);
}
