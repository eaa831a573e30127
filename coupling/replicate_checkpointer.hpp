#pragma once
/// The timer and the interrupt of a DEM replicate's checkpoints, shared by the transfer points' matrix
/// builds and the bunker's filling.
#include <chrono>
#include <cstdint>
#include <functional>
#include <utility>

#include "dem/simulation.hpp"

namespace st::coupling {

/// Writes a replicate's checkpoint every `interval` wall seconds (0: never on a timer) and, once
/// `interrupt` returns true, one last time; the run's stop rule then stops it (interrupted()).
class ReplicateCheckpointer final : public dem::StepObserver {
 public:
  ReplicateCheckpointer(double interval, std::function<bool()> interrupt, std::function<void()> write)
      : m_interval(interval), m_interrupt(std::move(interrupt)), m_write(std::move(write)), m_last(std::chrono::steady_clock::now()) {}
  void after_step(dem::Simulation&) override {
    if (m_interrupted) return;
    if (m_interrupt && m_interrupt()) {
      m_write();
      m_interrupted = true;
      return;
    }
    if (!(m_interval > 0.0) || ++m_steps % 64 != 0) return;  // (the clock read every 64 steps)
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - m_last).count() < m_interval) return;
    m_write();
    m_last = std::chrono::steady_clock::now();
  }
  bool interrupted() const { return m_interrupted; }

 private:
  double m_interval;
  std::function<bool()> m_interrupt;
  std::function<void()> m_write;
  std::chrono::steady_clock::time_point m_last;
  std::uint64_t m_steps = 0;
  bool m_interrupted = false;
};

}  // namespace st::coupling
