/// Long DEM runs survive interruption: `sintertwin dem` killed with SIGKILL at a random moment (0-300 ms after
/// its first checkpoint, which comes 0.3 s of wall time into a run of about 1.8 s) leaves its
/// last checkpoint readable and resumable; SIGINT (and TERM) stop it cleanly with a checkpoint and exit 1.
/// Either way the resumed run ends bit for bit where an uninterrupted one ends, and its results hold the
/// whole history (series, snapshots, breakage events, the ParaView collection) exactly as that run's.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "core/hdf5.hpp"
#include "dem/scenario.hpp"
#include "test_util.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using st::core::Hdf5Reader;
using st::test::source_path;

const std::string kCase = source_path("tests/data/dem/interrupt_feed.yaml");

/// `sintertwin dem kCase --quiet --out out`, stdout and stderr to out.log (beside the directory).
pid_t spawn_dem(const std::string& out) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string log = out + ".log";
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<std::string> args = {SINTERTWIN_EXE, "dem", kCase, "--quiet", "--out", out};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, SINTERTWIN_EXE, &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  EXPECT_EQ(rc, 0) << "posix_spawn " << SINTERTWIN_EXE;
  return rc == 0 ? pid : -1;
}

/// Waits until the run's first checkpoint is on disk (or the process ended); true if it is still running.
bool wait_for_first_checkpoint(pid_t pid, const std::string& out) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    if (fs::exists(out + "/results.h5")) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The uninterrupted run, once per test process (ctest runs each test in its own, in parallel).
const std::string& reference_dir() {
  static const std::string dir = [] {
    const std::string d = (fs::temp_directory_path() / "st_dem_interrupt" / ("full_" + std::to_string(getpid()))).string();
    fs::remove_all(d);
    st::dem::run_scenario(st::dem::Scenario::load(kCase), d, nullptr);
    return d;
  }();
  return dir;
}

/// A resumed run's results against the uninterrupted run's: the final state bit for bit, and the whole
/// history (every series sample, every snapshot, every breakage decision).
void expect_same_run(const std::string& resumed, const std::string& what) {
  const Hdf5Reader a(reference_dir() + "/results.h5"), b(resumed + "/results.h5");
  EXPECT_EQ(b.attribute("/", "status"), "complete") << what;
  for (const char* d : {"/checkpoint/position", "/checkpoint/velocity", "/checkpoint/angular_momentum", "/checkpoint/clock",
                        "/series/time", "/series/kinetic_energy", "/series/dissipated_energy", "/series/contacts",
                        "/walls/plate/force", "/outflow/mass_by_template", "/outflow/fed_by_template"})
    EXPECT_EQ(a.doubles(d), b.doubles(d)) << what << ": " << d;
  EXPECT_EQ(a.u64("/checkpoint/id"), b.u64("/checkpoint/id")) << what;
  const auto snaps = a.children("/snapshots");
  ASSERT_EQ(snaps, b.children("/snapshots")) << what;
  for (const auto& k : snaps)
    EXPECT_EQ(a.doubles("/snapshots/" + k + "/position"), b.doubles("/snapshots/" + k + "/position")) << what << " snapshot " << k;
  EXPECT_EQ(a.children("/breakage"), b.children("/breakage")) << what;
  EXPECT_EQ(a.doubles("/breakage/time"), b.doubles("/breakage/time")) << what;
  // the ParaView collection lists every snapshot's three files, all present
  const std::string pvd = read_text(resumed + "/run.pvd"), ref = read_text(reference_dir() + "/run.pvd");
  EXPECT_EQ(pvd, ref) << what;
  for (std::size_t k = 0; k < snaps.size(); ++k)
    EXPECT_TRUE(fs::exists(resumed + "/" + (k < 10 ? "particles_000" : "particles_00") + std::to_string(k) + ".vtp")) << what << " " << k;
  // nothing temporary is left behind, the killed process's work file included
  for (const auto& e : fs::directory_iterator(resumed))
    EXPECT_NE(e.path().filename().string().rfind(".results.h5.tmp.", 0), 0u) << what << ": " << e.path();
}

TEST(Interrupt, SigkillAtARandomMomentLeavesAResumableCheckpoint) {
  const Hdf5Reader full(reference_dir() + "/results.h5");
  const std::uint64_t end = full.u64("/checkpoint/end_step").at(0);
  std::mt19937 rng(20261215);
  for (int trial = 0; trial < 2; ++trial) {
    const std::string out = (fs::temp_directory_path() / "st_dem_interrupt" / ("killed_" + std::to_string(trial))).string();
    fs::remove_all(out);
    const pid_t pid = spawn_dem(out);
    ASSERT_GT(pid, 0);
    ASSERT_TRUE(wait_for_first_checkpoint(pid, out)) << "the run ended before its first checkpoint: " << read_text(out + ".log");
    std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 300)(rng)));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the run finished before the kill: lengthen the case";
    std::uint64_t reached = 0;
    {
      // what a user finds: a readable results file whose checkpoint says where it stopped
      const Hdf5Reader k(out + "/results.h5");
      EXPECT_EQ(k.attribute("/", "status"), "checkpoint");
      EXPECT_EQ(k.u64("/checkpoint/end_step").at(0), end);
      reached = k.u64("/checkpoint/counters").at(0);  // the step count
      EXPECT_LT(reached, end);
      EXPECT_EQ(k.doubles("/series/time").size(), k.doubles("/series/kinetic_energy").size());
      EXPECT_FALSE(k.children("/snapshots").empty());
    }
    // resumed in place (the default output directory of a user who just runs it again with --restart)
    const st::dem::DemRunSummary r = st::dem::run_scenario(st::dem::Scenario::load(kCase), out, nullptr, out + "/results.h5");
    EXPECT_FALSE(r.interrupted);
    EXPECT_EQ(r.steps + reached, end) << "trial " << trial;
    expect_same_run(out, "killed, trial " + std::to_string(trial));
  }
}

TEST(Interrupt, SigintStopsCleanlyWithACheckpointAndExit1) {
  for (const int sig : {SIGINT, SIGTERM}) {
    const std::string name = sig == SIGINT ? "sigint" : "sigterm";
    const std::string out = (fs::temp_directory_path() / "st_dem_interrupt" / name).string();
    fs::remove_all(out);
    const pid_t pid = spawn_dem(out);
    ASSERT_GT(pid, 0);
    ASSERT_TRUE(wait_for_first_checkpoint(pid, out)) << read_text(out + ".log");
    kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status)) << name << ": the process did not exit by itself";
    EXPECT_EQ(WEXITSTATUS(status), 1) << name;
    const std::string log = read_text(out + ".log");
    EXPECT_NE(log.find("interrupted at t = "), std::string::npos) << log;
    EXPECT_NE(log.find("--restart " + out + "/results.h5"), std::string::npos) << log;
    {
      const Hdf5Reader k(out + "/results.h5");
      EXPECT_EQ(k.attribute("/", "status"), "interrupted") << name;
    }
    // resumed into another directory: the first part's history (ParaView files too) is carried over
    const std::string resumed = out + "_resumed";
    fs::remove_all(resumed);
    st::dem::run_scenario(st::dem::Scenario::load(kCase), resumed, nullptr, out + "/results.h5");
    expect_same_run(resumed, name);
  }
}

TEST(Interrupt, RestartFromAFileOfAnotherScenarioIsRefusedBeforeTheFirstStep) {
  const std::string out = (fs::temp_directory_path() / "st_dem_interrupt" / "other").string();
  fs::remove_all(out);
  st::dem::Scenario s = st::dem::Scenario::load(source_path("examples/impact_test/impact_test.yaml"));
  s.vtk = false;
  EXPECT_ANY_THROW(st::dem::run_scenario(s, out, nullptr, reference_dir() + "/results.h5"));
  EXPECT_FALSE(fs::exists(out + "/results.h5"));
}

}  // namespace
