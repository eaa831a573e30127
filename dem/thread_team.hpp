#pragma once
// The threads of a system's steps: workers that stay alive between the loops of a step and wait spinning.
#include <atomic>
#include <cstddef>
#include <exception>
#include <memory>
#include <thread>
#include <type_traits>
#include <vector>

namespace st::dem {

/// A fixed team of threads for the loops of a time step: `run(body)` calls body(t) for t = 0 .. size() - 1,
/// t = 0 on the calling thread and t on worker t, and returns when all have returned.
///
/// Why not an OpenMP region per loop: a step enters some seven loops, and on this project's 2-core VM an
/// OpenMP fork and join costs 2.3 us and a barrier 1.1 us, a hand-off to a spinning worker 0.17 us
/// (`/tmp` harness of 2026-12-23, 200 000 repetitions; README, "A team instead of OpenMP regions"). For a
/// belt transfer of 300 polyhedra at 63 us per step, 16 us of fork-join per step took all the second
/// thread could give. A worker spins for a short while after each job (`kSpin`), then sleeps on the job
/// counter (a futex), so an idle team costs no core; the caller spins while it waits for the workers. A
/// waiting thread yields its core after 256 pauses (more threads than cores: see relax in thread_team.cpp).
///
/// The team is not reentrant (a body must not call run) and is driven by one thread at a time. An
/// exception thrown by a body is caught on its thread and rethrown by run, the lowest t's first, after
/// all have returned.
class ThreadTeam {
 public:
  /// A team of `threads` (at least 1; threads - 1 workers are started).
  explicit ThreadTeam(int threads);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  /// The number of threads, the caller included.
  int size() const { return static_cast<int>(m_workers.size()) + 1; }

  /// body(t) for every t in [0, size()), each on its own thread; returns when all are done.
  template <class F>
  void run(F&& body) {
    using Body = std::remove_reference_t<F>;
    dispatch(const_cast<void*>(static_cast<const void*>(&body)), [](void* ctx, int t) { (*static_cast<Body*>(ctx))(t); });
  }

  /// How long a worker spins for its next job before it sleeps [s].
  static constexpr double kSpin = 200e-6;

 private:
  using Call = void (*)(void*, int);
  void dispatch(void* ctx, Call call);
  void work(int t);

  std::vector<std::thread> m_workers;
  std::vector<std::exception_ptr> m_error;  ///< per thread: what its body threw in the current job
  void* m_ctx = nullptr;                    ///< the current job's body
  Call m_call = nullptr;
  std::atomic<unsigned> m_job{0};           ///< counts the jobs handed out; a worker waits for it to change
  std::atomic<int> m_done{0};               ///< workers finished with the current job
  std::atomic<bool> m_quit{false};
};

/// A system's team, made on first use for the number of threads asked: a copy of the system gets none
/// (it makes its own when it steps on threads), so a system stays copyable.
class TeamSlot {
 public:
  TeamSlot() = default;
  TeamSlot(const TeamSlot&) {}
  TeamSlot& operator=(const TeamSlot&) {
    m_team.reset();
    return *this;
  }
  TeamSlot(TeamSlot&&) noexcept = default;
  TeamSlot& operator=(TeamSlot&&) noexcept = default;

  /// The team of `threads` threads (re-made when the count changed).
  ThreadTeam& get(int threads) {
    if (!m_team || m_team->size() != threads) m_team = std::make_unique<ThreadTeam>(threads);
    return *m_team;
  }

 private:
  std::unique_ptr<ThreadTeam> m_team;
};

}  // namespace st::dem
