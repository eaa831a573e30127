#include "pbm/cvode.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cstring>

namespace st::pbm {

namespace {
N_Vector nv(void* p) { return static_cast<N_Vector>(p); }
}  // namespace

void Cvode::check(int flag, const char* call) const {
  if (flag >= 0) return;
  const char* name = CVodeGetReturnFlagName(flag);
  std::string msg = std::string(call) + " failed with " + (name ? name : "an unknown flag") + " (" +
                    std::to_string(flag) + ")";
  if (name) free(const_cast<char*>(name));
  throw SundialsError(msg);
}

int Cvode::rhs_callback(double t, void* y, void* ydot, void* user) {
  auto* self = static_cast<Cvode*>(user);
  try {
    self->m_system.rhs(t, N_VGetArrayPointer(nv(y)), N_VGetArrayPointer(nv(ydot)));
    return 0;
  } catch (...) {
    self->m_error = std::current_exception();
    return -1;
  }
}

int Cvode::root_callback(double t, void* y, double* g, void* user) {
  auto* self = static_cast<Cvode*>(user);
  try {
    self->m_system.roots(t, N_VGetArrayPointer(nv(y)), g);
    return 0;
  } catch (...) {
    self->m_error = std::current_exception();
    return -1;
  }
}

Cvode::Cvode(OdeSystem& system, double t0, const Eigen::VectorXd& y0, const CvodeOptions& opt)
    : m_system(system), m_t(t0) {
  const auto n = static_cast<sunindextype>(system.size());
  if (static_cast<Eigen::Index>(n) != y0.size()) throw std::invalid_argument("Cvode: state size mismatch");
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0) throw SundialsError("SUNContext_Create failed");
  m_ctx = ctx;
  try {
    N_Vector y = N_VNew_Serial(n, ctx);
    if (!y) throw SundialsError("N_VNew_Serial failed");
    m_y = y;
    std::memcpy(N_VGetArrayPointer(y), y0.data(), sizeof(double) * static_cast<std::size_t>(n));
    m_mem = CVodeCreate(CV_BDF, ctx);
    if (!m_mem) throw SundialsError("CVodeCreate failed");
    check(CVodeInit(m_mem, reinterpret_cast<CVRhsFn>(&Cvode::rhs_callback), t0, y), "CVodeInit");
    check(CVodeSetUserData(m_mem, this), "CVodeSetUserData");
    check(CVodeSStolerances(m_mem, opt.rtol, opt.atol), "CVodeSStolerances");
    check(CVodeSetMaxNumSteps(m_mem, opt.max_steps), "CVodeSetMaxNumSteps");
    if (opt.max_step > 0.0) check(CVodeSetMaxStep(m_mem, opt.max_step), "CVodeSetMaxStep");
    if (opt.linear == CvodeOptions::Linear::dense) {
      SUNMatrix A = SUNDenseMatrix(n, n, ctx);
      if (!A) throw SundialsError("SUNDenseMatrix failed");
      m_A = A;
      SUNLinearSolver LS = SUNLinSol_Dense(y, A, ctx);
      if (!LS) throw SundialsError("SUNLinSol_Dense failed");
      m_LS = LS;
      check(CVodeSetLinearSolver(m_mem, LS, A), "CVodeSetLinearSolver");
    } else {
      SUNLinearSolver LS = SUNLinSol_SPGMR(y, SUN_PREC_NONE, 0, ctx);
      if (!LS) throw SundialsError("SUNLinSol_SPGMR failed");
      m_LS = LS;
      check(CVodeSetLinearSolver(m_mem, LS, nullptr), "CVodeSetLinearSolver");
    }
    if (system.n_roots() > 0) {
      check(CVodeRootInit(m_mem, static_cast<int>(system.n_roots()), reinterpret_cast<CVRootFn>(&Cvode::root_callback)),
            "CVodeRootInit");
      m_roots.assign(system.n_roots(), 0);
    }
  } catch (...) {
    this->~Cvode();
    throw;
  }
}

Cvode::~Cvode() {
  if (m_mem) CVodeFree(&m_mem);
  if (m_LS) SUNLinSolFree(static_cast<SUNLinearSolver>(m_LS));
  if (m_A) SUNMatDestroy(static_cast<SUNMatrix>(m_A));
  if (m_y) N_VDestroy(nv(m_y));
  if (m_ctx) {
    SUNContext ctx = static_cast<SUNContext>(m_ctx);
    SUNContext_Free(&ctx);
  }
  m_mem = m_LS = m_A = m_y = m_ctx = nullptr;
}

Cvode::Status Cvode::advance(double t_out) {
  if (t_out <= m_t) return Status::reached;
  check(CVodeSetStopTime(m_mem, t_out), "CVodeSetStopTime");
  double t = m_t;
  const int flag = CVode(m_mem, t_out, nv(m_y), &t, CV_NORMAL);
  if (m_error) {
    auto e = m_error;
    m_error = nullptr;
    std::rethrow_exception(e);
  }
  check(flag, "CVode");
  m_t = t;
  if (flag == CV_ROOT_RETURN) {
    check(CVodeGetRootInfo(m_mem, m_roots.data()), "CVodeGetRootInfo");
    return Status::root;
  }
  return Status::reached;
}

void Cvode::reinit(double t0, const Eigen::VectorXd& y0) {
  std::memcpy(N_VGetArrayPointer(nv(m_y)), y0.data(), sizeof(double) * static_cast<std::size_t>(y0.size()));
  check(CVodeReInit(m_mem, t0, nv(m_y)), "CVodeReInit");
  m_t = t0;
}

Eigen::VectorXd Cvode::state() const {
  const auto n = static_cast<Eigen::Index>(m_system.size());
  return Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(nv(m_y)), n);
}

long Cvode::steps() const {
  long n = 0;
  check(CVodeGetNumSteps(m_mem, &n), "CVodeGetNumSteps");
  return n;
}

long Cvode::rhs_evaluations() const {
  long n = 0;
  check(CVodeGetNumRhsEvals(m_mem, &n), "CVodeGetNumRhsEvals");
  return n;
}

}  // namespace st::pbm
