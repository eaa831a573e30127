#pragma once
/// Ctrl-C (SIGINT) and SIGTERM as a request the long commands poll: `dem` after every step, `matrices`
/// (and every command that builds DEM matrices) after every step of every running replicate.
#include <csignal>

namespace st::app {

namespace detail {
inline volatile std::sig_atomic_t g_interrupt = 0;
extern "C" inline void on_interrupt(int) { g_interrupt = 1; }
}  // namespace detail

/// SIGINT and SIGTERM set a flag the run polls, for the life of the guard; each handler resets itself
/// (SA_RESETHAND), so a second signal terminates the process as usual.
class InterruptGuard {
 public:
  InterruptGuard() {
    detail::g_interrupt = 0;
    struct sigaction sa {};
    sa.sa_handler = detail::on_interrupt;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &sa, &m_int);
    sigaction(SIGTERM, &sa, &m_term);
  }
  ~InterruptGuard() {
    sigaction(SIGINT, &m_int, nullptr);
    sigaction(SIGTERM, &m_term, nullptr);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  static bool requested() { return detail::g_interrupt != 0; }

 private:
  struct sigaction m_int {}, m_term {};
};

}  // namespace st::app
