#pragma once
/// The examples' progress line: at most every two seconds of wall time, on standard error, the simulated
/// time, the particles and contacts, steps per second and the time left of the loop being run.
#include <fmt/format.h>

#include <chrono>
#include <iostream>
#include <string>

#include "dem/system.hpp"

namespace st::examples {

class StepProgress {
 public:
  /// `what`: the loop's name; `steps`: how many steps it will run [-].
  StepProgress(std::string what, long steps) : m_what(std::move(what)), m_steps(steps) {}
  /// After step `done` (1-based) of the loop.
  void operator()(long done, const dem::System& sys) {
    const auto now = std::chrono::steady_clock::now();
    if (done < m_steps && now - m_last < std::chrono::seconds(2)) return;
    m_last = now;
    const double wall = std::chrono::duration<double>(now - m_start).count();
    const double rate = done / std::max(wall, 1e-9);
    std::cerr << fmt::format("\r  {}: t = {:.3f} s, {} particles, {} contacts, {:.3g} steps/s, {:.0f} s left   ", m_what, sys.time(),
                             sys.size(), sys.contact_count(), rate, (m_steps - done) / std::max(rate, 1e-9))
              << (done == m_steps ? "\n" : "") << std::flush;
  }

 private:
  std::string m_what;
  long m_steps;
  std::chrono::steady_clock::time_point m_start = std::chrono::steady_clock::now(), m_last = m_start;
};

}  // namespace st::examples
