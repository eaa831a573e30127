#include "dem/thread_team.hpp"

#include <chrono>
#include <stdexcept>
#include <string>
#include <system_error>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace st::dem {

namespace {
inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

/// One turn of a wait loop: a pause for the first 256 turns (a few microseconds), then the core offered to
/// another thread: a worker that the OS took off its core, when more threads run than there are cores, gets
/// it back at once instead of after the spinning thread's time slice. Measured on the 2-core VM: three
/// threads of one system (`Threads.SerialAndThreadedRunsGiveTheSameTrajectories`, 1, 2 and 3 threads)
/// 9.0 s with the yield after 4096 pauses, 1.3 s after 256; two such processes at once 18.2 s against
/// 2.8 s; the belt transfer on two threads alone on the VM 17.2-17.7 s against 16.9-17.0 s.
inline void relax(unsigned spins) {
  if (spins < 256)
    cpu_relax();
  else
    std::this_thread::yield();
}

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
}  // namespace

ThreadTeam::ThreadTeam(int threads) {
  if (threads < 1) throw std::invalid_argument("ThreadTeam: at least one thread, asked for " + std::to_string(threads));
  m_error.resize(static_cast<std::size_t>(threads));
  m_workers.reserve(static_cast<std::size_t>(threads - 1));
  try {
    for (int t = 1; t < threads; ++t) m_workers.emplace_back([this, t] { work(t); });
  } catch (const std::system_error& e) {
    m_quit.store(true);
    m_job.fetch_add(1);
    m_job.notify_all();
    for (auto& w : m_workers) w.join();
    throw std::runtime_error(std::string("ThreadTeam: std::thread could not start a worker: ") + e.what());
  }
}

ThreadTeam::~ThreadTeam() {
  m_quit.store(true, std::memory_order_relaxed);
  m_job.fetch_add(1, std::memory_order_release);
  m_job.notify_all();
  for (auto& w : m_workers) w.join();
}

void ThreadTeam::work(int t) {
  unsigned seen = 0;
  for (;;) {
    // spin for the next job (checking the clock every 1024 pauses), then sleep until the counter changes
    unsigned job = m_job.load(std::memory_order_acquire);
    if (job == seen) {
      const double until = now_s() + kSpin;
      for (unsigned spins = 1; (job = m_job.load(std::memory_order_acquire)) == seen; ++spins) {
        relax(spins);
        if (spins % 256 == 0 && now_s() > until) {
          m_job.wait(seen, std::memory_order_acquire);
          spins = 0;
        }
      }
    }
    seen = job;
    if (m_quit.load(std::memory_order_relaxed)) return;
    try {
      m_call(m_ctx, t);
    } catch (...) {
      m_error[static_cast<std::size_t>(t)] = std::current_exception();
    }
    m_done.fetch_add(1, std::memory_order_release);
  }
}

void ThreadTeam::dispatch(void* ctx, Call call) {
  if (m_workers.empty()) {
    call(ctx, 0);
    return;
  }
  m_ctx = ctx;
  m_call = call;
  m_done.store(0, std::memory_order_relaxed);
  m_job.fetch_add(1, std::memory_order_release);  // publishes the body and the reset count
  m_job.notify_all();                              // (no system call while every worker spins)
  try {
    call(ctx, 0);
  } catch (...) {
    m_error[0] = std::current_exception();
  }
  const int workers = static_cast<int>(m_workers.size());
  for (unsigned spins = 1; m_done.load(std::memory_order_acquire) != workers; ++spins) relax(spins);
  for (auto& e : m_error)
    if (e) {
      std::exception_ptr first = e;
      for (auto& f : m_error) f = nullptr;
      std::rethrow_exception(first);
    }
}

}  // namespace st::dem
