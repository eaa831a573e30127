#pragma once
/// A thin owner of a SUNDIALS CVODE integrator (BDF, dense Newton), used through the public API only.
/// Every return value is checked; a failure becomes a SundialsError naming the call and its flag.
#include <Eigen/Dense>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

namespace st::pbm {

class SundialsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A system dy/dt = f(t, y) with optional root functions g(t, y) (events).
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual std::size_t size() const = 0;
  virtual void rhs(double t, const double* y, double* ydot) = 0;
  virtual std::size_t n_roots() const { return 0; }
  virtual void roots(double /*t*/, const double* /*y*/, double* /*g*/) {}
};

struct CvodeOptions {
  double rtol = 1e-8;        ///< relative tolerance [-]
  double atol = 1e-12;       ///< absolute tolerance, in the unit of y
  long max_steps = 200000;   ///< per advance() call
  double max_step = 0.0;     ///< largest internal step [s]; 0 = unlimited
  /// Newton linear solver: dense (finite-difference Jacobian) for small systems, or matrix-free
  /// GMRES for large ones (a dynamic flowsheet), where a dense Jacobian costs one RHS per state.
  enum class Linear { dense, gmres } linear = Linear::dense;
};

class Cvode {
 public:
  Cvode(OdeSystem& system, double t0, const Eigen::VectorXd& y0, const CvodeOptions& options = {});
  ~Cvode();
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;

  enum class Status { reached, root };
  /// Integrates to `t_out` (never beyond it); stops early at a root of the system's root functions.
  Status advance(double t_out);
  /// Restarts from a new state (after a discontinuity: an event, a schedule step).
  void reinit(double t0, const Eigen::VectorXd& y0);
  double time() const { return m_t; }
  Eigen::VectorXd state() const;
  /// Direction flags of the roots found by the last advance() that returned Status::root.
  const std::vector<int>& roots_found() const { return m_roots; }
  long steps() const;
  long rhs_evaluations() const;

 private:
  static int rhs_callback(double t, void* y, void* ydot, void* user);
  static int root_callback(double t, void* y, double* g, void* user);
  void check(int flag, const char* call) const;

  OdeSystem& m_system;
  void* m_ctx = nullptr;   // SUNContext
  void* m_y = nullptr;     // N_Vector
  void* m_A = nullptr;     // SUNMatrix
  void* m_LS = nullptr;    // SUNLinearSolver
  void* m_mem = nullptr;   // CVODE memory
  double m_t = 0.0;
  std::vector<int> m_roots;
  std::exception_ptr m_error;
};

}  // namespace st::pbm
