// Studies (`sintertwin study`): small versions of the machinery, tens of particles. What is asserted: each
// option's replicates are the DEM source's replicates (their particles add up, each conserves mass, the
// mean and spread are those of the replicates), the thesis's statements are read from the reference file
// and judged by our numbers, the outputs are written (HDF5 that the reader opens, CSV, HTML with error
// bars, the validation section) and a study resumes from the cache; bad study files are located; a failed
// replicate is reported by option and replicate and nothing is written. And the rotor record the turbine
// study reads: the torque about the axis times the speed is the work of the stream, kept in the cache.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "core/hdf5.hpp"
#include "coupling/dem_source.hpp"
#include "dem_source_util.hpp"
#include "plant/flowsheet.hpp"
#include "study/study.hpp"
#include "test_util.hpp"

using namespace st;
namespace fs = std::filesystem;

namespace {

const char* kFolder = "sintertwin_study";

std::string flowsheet_text() {
  return "name: study drop\nmaterials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") +
         "}\n"
         "units:\n"
         "  - {name: src, type: sinter_plant, mass_flow: 100 t/h, psd: {40 mm: 60 %, 25 mm: 40 %}}\n"
         "  - {name: tp, type: transfer, feed: src, device: free_drop, drop_height: 2 m, surface: steel}\n"
         "  - {name: bf, type: blast_furnace, feed: tp, partition: sharp, aperture: 6.3 mm, residence_time: 0 s}\n"
         "  - {name: rf, type: return_fines, feed: bf.undersize}\n";
}

std::string reference_text() {
  return "drop:\n"
         "  source: a test\n"
         "  compared: nothing is lost here\n"
         "  checks:\n"
         "    - {kind: fines_difference, option: high, baseline: low, value: 0 %, tolerance: 100 %, text: the higher drop makes "
         "about as many fines}\n"
         "    - {kind: lowest_fines, expected: low, text: the lower drop makes the least fines}\n"
         "    - {kind: statement, text: a figure, compared: its data are lost}\n";
}

std::string study_text(const std::string& extra_option = "") {
  return "title: two drop heights\n"
         "flowsheet: flowsheet.yaml\n"
         "node: tp\n"
         "replicates: 3\n"
         "seed: 4\n"
         "matrix: {particles: 24, calibration_impacts: 20}\n"
         "options:\n"
         "  - {label: low, set: [tp.drop_height=1 m]}\n"
         "  - {label: high, set: [tp.drop_height=5 m]}\n" +
         extra_option +
         "baseline: low\n"
         "reference: reference.yaml\n"
         "reference_key: drop\n";
}

/// The study, its flowsheet and its reference in a folder of the test's own (tests run side by side).
std::string write_study(const std::string& test, const std::string& name, const std::string& text) {
  const std::string folder = std::string(kFolder) + "/" + test;
  test::write_temp(folder, "flowsheet.yaml", flowsheet_text());
  test::write_temp(folder, "reference.yaml", reference_text());
  return test::write_temp(folder, name, text);
}

std::string config_error(const std::string& name, const std::string& text) {
  try {
    study::StudyDefinition::load(write_study("errors", name, text));
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(Study, RunsItsOptionsByReplicatesAndWritesItsReport) {
  auto ctx = test::fresh_dem_source(std::string(kFolder) + "/run");
  const std::string file = write_study("run", "study.yaml", study_text());
  const study::StudyDefinition s = study::StudyDefinition::load(file);
  ASSERT_EQ(s.options.size(), 2u);
  ASSERT_EQ(s.checks.size(), 3u);
  const study::StudyResult r = study::run_study(s, *ctx);
  ASSERT_EQ(r.options.size(), 2u);
  const auto at = std::find(r.class_labels.begin(), r.class_labels.end(), "25-40 mm");
  ASSERT_NE(at, r.class_labels.end());
  const auto coarse = static_cast<std::size_t>(at - r.class_labels.begin());  // the coarsest class fed
  for (const study::OptionResult& o : r.options) {
    SCOPED_TRACE(o.label);
    ASSERT_EQ(o.replicates.size(), 3u);
    std::size_t particles = 0;
    std::vector<double> fines;
    for (const study::ReplicateFigures& q : o.replicates) {
      particles += q.particles;
      EXPECT_GT(q.particles, 0u);
      EXPECT_NEAR(q.psd_after.sum(), 1.0, 1e-12);  // each replicate conserves mass
      EXPECT_NEAR(q.increase.sum(), 0.0, 1e-12);
      EXPECT_GE(q.psd_after.minCoeff(), 0.0);
      EXPECT_LE(q.increase(static_cast<Eigen::Index>(coarse)), 1e-15);  // the coarsest class fed only loses
      EXPECT_NEAR(q.fines, q.increase.tail(static_cast<Eigen::Index>(q.increase.size() - r.first_fines)).sum(), 1e-15);
      fines.push_back(q.fines);
      EXPECT_GE(q.broken, q.fines - 1e-15);  // fines come out of broken feed
      EXPECT_LE(q.broken, 1.0);
      // the coarsest fed class gets nothing from coarser ones: all it loses is broken feed
      EXPECT_GE(q.broken, -q.increase(static_cast<Eigen::Index>(coarse)) - 1e-15);
      EXPECT_FALSE(std::isfinite(q.torque_mean));  // no rotating wall in a free drop
    }
    EXPECT_EQ(particles, o.report.particles);  // the replicates are the matrix's particles
    const double mean = std::accumulate(fines.begin(), fines.end(), 0.0) / 3.0;
    double ss = 0.0;
    for (double f : fines) ss += (f - mean) * (f - mean);
    EXPECT_NEAR(o.fines.mean, mean, 1e-15);
    EXPECT_NEAR(o.fines.sd, std::sqrt(ss / 2.0), 1e-15);
    EXPECT_EQ(o.fines.n, 3);
    EXPECT_NEAR(o.fines.half_width95(), 4.303 * o.fines.sd / std::sqrt(3.0), 1e-12);
    // the plant's return fines: the forecast with its bootstrap interval around it
    ASSERT_TRUE(o.return_fines95.has_value());
    EXPECT_LE(o.return_fines95->first, o.return_fines95->second);
  }
  // the plant's return fines against the baseline: paired draws, so the baseline's own difference is exactly zero
  EXPECT_EQ(r.options[0].return_fines_difference, 0.0);
  ASSERT_TRUE(r.options[0].return_fines_difference95.has_value());
  EXPECT_EQ(r.options[0].return_fines_difference95->first, 0.0);
  EXPECT_EQ(r.options[0].return_fines_difference95->second, 0.0);
  EXPECT_DOUBLE_EQ(r.options[1].return_fines_difference, r.options[1].return_fines - r.options[0].return_fines);
  ASSERT_TRUE(r.options[1].return_fines_difference95.has_value());
  EXPECT_LE(r.options[1].return_fines_difference95->first, r.options[1].return_fines_difference95->second);
  // the higher drop breaks more of the feed (5 m on steel against 1 m: 49 against 10 J/kg): the coarse class loses more
  EXPECT_LT(r.options[1].increase[coarse].mean, r.options[0].increase[coarse].mean);
  // the checks: our numbers judged as their kinds say
  ASSERT_EQ(r.checks.size(), 3u);
  const study::CheckResult& diff = r.checks[0];
  const double d = r.options[1].fines.mean - r.options[0].fines.mean;
  EXPECT_EQ(diff.verdict, "agrees") << diff.ours << " " << diff.why;  // tolerance 100 %: anything between -100 % and 100 %
  EXPECT_NE(diff.ours.find(fmt::format("{:.2f} %", 100 * d)), std::string::npos) << diff.ours;
  const study::CheckResult& low = r.checks[1];
  // agrees or disagrees only where the difference is beyond its 95 % interval
  const double gap = std::abs(r.options[1].fines.mean - r.options[0].fines.mean);
  const double sa = r.options[0].fines.sd / std::sqrt(3.0), sb = r.options[1].fines.sd / std::sqrt(3.0);
  const double half = 4.303 * std::sqrt(sa * sa + sb * sb);
  if (gap <= half)
    EXPECT_EQ(low.verdict, "inconclusive") << low.why;
  else
    EXPECT_EQ(low.verdict, r.options[0].fines.mean < r.options[1].fines.mean ? "agrees" : "disagrees") << low.why;
  EXPECT_EQ(r.checks[2].verdict, "not compared");
  EXPECT_EQ(r.checks[2].why, "its data are lost");
  // the outputs
  const fs::path out = fs::temp_directory_path() / kFolder / "run" / "out";
  fs::remove_all(out);
  fs::create_directories(out);
  study::write_study_h5((out / "study.h5").string(), r);
  study::write_study_csv((out / "study.csv").string(), r);
  study::write_study_html((out / "study.html").string(), r);
  std::ostringstream md;
  study::write_validation_section(md, r);
  core::Hdf5Reader h5((out / "study.h5").string());
  EXPECT_EQ(h5.strings("/options"), (std::vector<std::string>{"low", "high"}));
  const std::vector<double> f = h5.doubles("/fines");
  ASSERT_EQ(f.size(), 6u);
  for (std::size_t k = 0; k < 2; ++k)
    for (std::size_t q = 0; q < 3; ++q) EXPECT_EQ(f[k * 3 + q], r.options[k].replicates[q].fines);
  EXPECT_EQ(h5.doubles("/increase").size(), 2u * 3u * r.class_labels.size());
  EXPECT_EQ(h5.strings("/checks/verdict").size(), 3u);
  std::ifstream html(out / "study.html");
  const std::string page((std::istreambuf_iterator<char>(html)), {});
  EXPECT_NE(page.find("class=\"error-bar\""), std::string::npos);
  EXPECT_NE(page.find("the lower drop makes the least fines"), std::string::npos);
  std::ifstream csv(out / "study.csv");
  const std::string rows((std::istreambuf_iterator<char>(csv)), {});
  EXPECT_NE(rows.find(fmt::format("high,fines,,2,{},-", r.options[1].replicates[2].fines)), std::string::npos);
  EXPECT_NE(md.str().find("| **agrees** |"), std::string::npos) << md.str();
  // the validation page: the verdicts counted per study, then the study's section
  std::ostringstream page_md;
  study::write_validation_page(page_md, {r});
  int agrees = 0, not_compared = 0, inconclusive = 0, disagrees = 0;
  for (const study::CheckResult& c : r.checks)
    (c.verdict == "agrees" ? agrees : c.verdict == "inconclusive" ? inconclusive : c.verdict == "disagrees" ? disagrees : not_compared)++;
  EXPECT_NE(page_md.str().find(fmt::format("| two drop heights | {} | {} | {} | {} |", agrees, disagrees, inconclusive, not_compared)),
            std::string::npos)
      << page_md.str();
  EXPECT_NE(page_md.str().find(md.str()), std::string::npos);
  // run again: every option read from the cache (a stopped study resumes), the same figures
  const study::StudyResult again = study::run_study(s, *ctx);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_TRUE(again.options[k].report.from_cache);
    EXPECT_EQ(again.options[k].fines.mean, r.options[k].fines.mean);
    EXPECT_EQ(again.options[k].increase[coarse].sd, r.options[k].increase[coarse].sd);
  }
}

TEST(Study, FileErrorsAreLocated) {
  auto ctx = test::fresh_dem_source(std::string(kFolder) + "/errors");  // the options' flowsheets name the dem source
  struct Case {
    std::string text, where, what;
  };
  const std::string base = study_text();
  const std::vector<Case> cases = {
      {base + "colour: red\n", "study_bad.yaml:13:1", "colour"},
      {study_text("  - {label: low, set: [tp.drop_height=2 m]}\n"), "study_bad.yaml:10:13", "twice"},
      {std::string(base).replace(base.find("particles: 24"), 13, "replicates: 2"), "study_bad.yaml:6:10", "the study sets them"},
      {std::string(base).replace(base.find("node: tp"), 8, "node: bf"), "study_bad.yaml:3:7", "a transfer unit"},
      {std::string(base).replace(base.find("tp.drop_height=1 m"), 18, "tp.drop_height"), "study_bad.yaml:8:24", "unit.key=value"},
      {std::string(base).replace(base.find("baseline: low"), 13, "baseline: middle"), "study_bad.yaml:10:11", "middle"},
      {std::string(base).replace(base.find("reference_key: drop"), 19, "reference_key: shatter"), "study_bad.yaml:12:16", "no entry 'shatter'"},
  };
  for (const Case& c : cases) {
    const std::string msg = config_error("study_bad.yaml", c.text);
    EXPECT_NE(msg.find(c.where), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.what), std::string::npos) << msg;
  }
  // an override of the flowsheet that its unit refuses is located at the option
  const std::string bad = std::string(base).replace(base.find("tp.drop_height=1 m"), 18, "tp.drop_height=high");
  const std::string msg = config_error("study_bad.yaml", bad);
  EXPECT_NE(msg.find("study option 'low'"), std::string::npos) << msg;
  // a check of the reference file that names no option of the study
  const std::string errors = std::string(kFolder) + "/errors";
  test::write_temp(errors, "reference_bad.yaml", "drop:\n  checks:\n    - {kind: fines_ratio, option: middle, value: 0.5, text: t}\n");
  const std::string unnamed = config_error("study_ref.yaml", std::string(base).replace(base.find("reference.yaml"), 14, "reference_bad.yaml"));
  EXPECT_NE(unnamed.find("reference_bad.yaml:3:35"), std::string::npos) << unnamed;
  // a check of an unknown kind: the known ones are named
  test::write_temp(errors, "reference_kind.yaml", "drop:\n  checks:\n    - {kind: fines_sum, option: low, value: 0.5, text: t}\n");
  const std::string kind = config_error("study_kind.yaml", std::string(base).replace(base.find("reference.yaml"), 14, "reference_kind.yaml"));
  EXPECT_NE(kind.find("fines_ratio"), std::string::npos) << kind;
}

// the program: a replicate that fails (a chute whose plate is a shelf: the stream rests on it) is reported
// with the option and the replicate, exit code 2 (the node's input), and no output directory appears
TEST(Study, AFailedReplicateIsReportedAndNothingIsWritten) {
  const std::string blocked =
      "  - {label: shelf, set: [\"tp.device={model: chute_baffle, baffle_drop: 0.3 m, baffle_angle: 80 deg}\", "
      "\"tp.matrix.hold_time=0.3 s\", \"tp.matrix.retained_limit=0\"]}\n";
  std::string text = study_text(blocked);
  text.replace(text.find("particles: 24"), 13, "particles: 9");
  const std::string file = write_study("blocked", "study_blocked.yaml", text);
  const fs::path dir = fs::temp_directory_path() / kFolder / "blocked" / "run";
  fs::remove_all(dir);
  const std::string cmd = fmt::format("{} study {} --out {} --cache {} --quiet > {} 2>&1", SINTERTWIN_EXE, file, (dir / "out").string(),
                                      (dir / "cache").string(), (dir.parent_path() / "blocked.log").string());
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  std::ifstream log(dir.parent_path() / "blocked.log");
  const std::string text_out((std::istreambuf_iterator<char>(log)), {});
  EXPECT_NE(text_out.find("(study option 'shelf')"), std::string::npos) << text_out;
  EXPECT_NE(text_out.find("replicate"), std::string::npos) << text_out;
  EXPECT_NE(text_out.find("blockage"), std::string::npos) << text_out;
  EXPECT_FALSE(fs::exists(dir / "out"));  // the options that ran are cached, nothing of the report is written
}

TEST(Study, ReplicateFiguresSplitTheParticlesByReplicateAndReadTheRotor) {
  // two classes; replicate 0: one particle of 1 kg that breaks in half; replicate 1: two particles that stay whole
  coupling::DemMatrix m;
  m.outcomes = pbm::ParticleOutcomes(2);
  m.outcomes.add(0, 1.0, {0.5, 0.5});
  m.outcomes.add(0, 1.0, {1.0, 0.0});
  m.outcomes.add(0, 2.0, {2.0, 0.0});
  m.replicate_particles = {1, 2};
  // replicate 0's rotor: 0.2 s of 3 N m after 0.1 s of nothing, at 2 rad/s: 1.2 J
  coupling::RotorRecord rr;
  rr.wall = "turbine";
  rr.omega = 2.0;
  rr.bin = 0.01;
  rr.torque.assign(10, 0.0);
  rr.torque.resize(30, 3.0);
  rr.work = 1.2;
  m.rotors = {{rr}, {rr}};
  Eigen::VectorXd inflow(2);
  inflow << 1.0, 0.0;
  const std::vector<study::ReplicateFigures> f = study::replicate_figures(m, inflow, 1, 1);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_DOUBLE_EQ(f[0].fines, 0.5);
  EXPECT_DOUBLE_EQ(f[0].increase(0), -0.5);
  EXPECT_EQ(f[1].fines, 0.0);
  EXPECT_DOUBLE_EQ(f[0].broken, 0.5);
  EXPECT_EQ(f[1].broken, 0.0);
  EXPECT_EQ(f[0].particles, 1u);
  EXPECT_EQ(f[1].particles, 2u);
  EXPECT_NEAR(f[0].torque_mean, 3.0, 1e-12);
  EXPECT_NEAR(f[0].torque_peak, 3.0, 1e-12);
  EXPECT_NEAR(f[0].power, 1.2 / 0.2, 1e-12);  // over the time the stream passes
  EXPECT_NEAR(f[0].power_peak, 6.0, 1e-12);
  // two identical transfers in series: the matrix applied twice
  const std::vector<study::ReplicateFigures> twice = study::replicate_figures(m, inflow, 2, 1);
  EXPECT_DOUBLE_EQ(twice[0].fines, 0.75);
  EXPECT_DOUBLE_EQ(twice[0].broken, 0.75);
  // a matrix without replicate boundaries (an earlier file) is refused, not split by guess
  m.replicate_particles.clear();
  EXPECT_THROW(study::replicate_figures(m, inflow, 1, 1), std::runtime_error);
  // spread: mean, sample deviation, Student t interval
  const study::Spread s = study::spread_of({1.0, 2.0, 3.0});
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.sd, 1.0);
  EXPECT_NEAR(s.half_width95(), 4.303 / std::sqrt(3.0), 1e-12);
}

// the rotor record of a turbine replicate: the stream's torque about the axis, binned; its work on the
// blades equals the speed times the time integral of that torque (the power of a rotating wall is torque
// times speed); one record per replicate, kept in the cache
TEST(Study, TurbineReplicatesRecordTheStreamsTorqueAndWork) {
  auto ctx = test::fresh_dem_source(std::string(kFolder) + "/turbine");
  const std::string text =
      "name: turbine\nmaterials: {sinter_A: " + test::source_path("configs/materials/sinter_A.yaml") +
      "}\n"
      "units:\n"
      "  - {name: src, type: sinter_plant, mass_flow: 100 t/h, psd: {40 mm: 50 %, 25 mm: 50 %}}\n"
      "  - {name: tp, type: transfer, feed: src, device: {model: cross_flow_turbine, rotational_speed: 30 rpm}, drop_height: 3 m, "
      "surface: sinter_bed, matrix: {source: dem, particles: 16, replicates: 2, precision: 0, calibration_impacts: 20}}\n"
      "  - {name: bf, type: blast_furnace, feed: tp, partition: sharp, aperture: 6.3 mm, residence_time: 0 s}\n"
      "  - {name: rf, type: return_fines, feed: bf.undersize}\n";
  const std::string file = test::write_temp(std::string(kFolder) + "/turbine", "turbine.yaml", text);
  coupling::DemMatrix seen;
  ctx->on_matrix = [&](const plant::TransferSpec&, const coupling::DemMatrix& m) { seen = m; };
  plant::Flowsheet::load(file).solve_steady();
  ASSERT_EQ(seen.rotors.size(), 2u);
  ASSERT_EQ(seen.replicate_particles.size(), 2u);
  for (const auto& rep : seen.rotors) {
    ASSERT_EQ(rep.size(), 1u);
    const coupling::RotorRecord& r = rep.front();
    EXPECT_EQ(r.wall, "turbine");
    EXPECT_NEAR(r.omega, 30.0 * M_PI / 30.0, 1e-12);
    double impulse = 0.0;
    for (double t : r.torque) impulse += t * r.bin;
    EXPECT_GT(std::abs(impulse), 0.0);
    EXPECT_NEAR(r.work, r.omega * impulse, 1e-6 * std::abs(r.work) + 1e-9);
    EXPECT_NEAR(static_cast<double>(r.torque.size()) * r.bin, r.duration, r.bin + 1e-12);
  }
  // read back from the cache: the same records
  coupling::DemMatrix cached;
  ctx->on_matrix = [&](const plant::TransferSpec&, const coupling::DemMatrix& m) { cached = m; };
  plant::Flowsheet::load(file).solve_steady();
  ASSERT_TRUE(cached.report.from_cache);
  ASSERT_EQ(cached.rotors.size(), 2u);
  for (std::size_t q = 0; q < 2; ++q) {
    EXPECT_EQ(cached.rotors[q][0].torque, seen.rotors[q][0].torque);
    EXPECT_EQ(cached.rotors[q][0].work, seen.rotors[q][0].work);
  }
  EXPECT_EQ(cached.replicate_particles, seen.replicate_particles);
}
