#include "fjr/plant/cvode_solver.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace fjr {

struct CvodeSolver::Impl {
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  Rhs f;
  int n = 0;

  static int rhs(sunrealtype t, N_Vector y, N_Vector dy, void* user) {
    auto* self = static_cast<Impl*>(user);
    self->f(t, N_VGetArrayPointer(y), N_VGetArrayPointer(dy));
    return 0;
  }
  ~Impl() {
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (mem) CVodeFree(&mem);
    if (ctx) SUNContext_Free(&ctx);
  }
};

CvodeSolver::CvodeSolver(int n, Rhs f, double t0, const std::vector<double>& y0, CvodeOptions opt)
    : impl_(std::make_unique<Impl>()), y_(y0), t_(t0) {
  Impl& m = *impl_;
  m.f = std::move(f);
  m.n = n;
  if (SUNContext_Create(nullptr, &m.ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  m.y = N_VNew_Serial(n, m.ctx);
  for (int i = 0; i < n; ++i) NV_Ith_S(m.y, i) = y0[static_cast<std::size_t>(i)];
  m.mem = CVodeCreate(CV_BDF, m.ctx);
  if (!m.mem || CVodeInit(m.mem, &Impl::rhs, t0, m.y) != CV_SUCCESS)
    throw std::runtime_error("CVodeInit failed");
  CVodeSetUserData(m.mem, &m);
  CVodeSStolerances(m.mem, opt.rtol, opt.atol);
  CVodeSetMaxNumSteps(m.mem, opt.max_steps);
  m.A = SUNDenseMatrix(n, n, m.ctx);
  m.LS = SUNLinSol_Dense(m.y, m.A, m.ctx);
  if (CVodeSetLinearSolver(m.mem, m.LS, m.A) != CV_SUCCESS)
    throw std::runtime_error("CVodeSetLinearSolver failed");
}

CvodeSolver::~CvodeSolver() = default;

bool CvodeSolver::advance(double t_out, double t_stop) {
  Impl& m = *impl_;
  CVodeSetStopTime(m.mem, t_stop);
  sunrealtype t_reached = t_;
  const int flag = CVode(m.mem, t_out, m.y, &t_reached, CV_NORMAL);
  t_ = t_reached;
  for (int i = 0; i < m.n; ++i) y_[static_cast<std::size_t>(i)] = NV_Ith_S(m.y, i);
  if (flag < 0) {
    char* name = CVodeGetReturnFlagName(flag);  // malloc'ed by SUNDIALS
    char at[96];
    std::snprintf(at, sizeof at, " (%d) at t = %.9g s", flag, t_reached);
    failure_ = std::string("CVODE failed: ") + (name ? name : "?") + at;
    std::free(name);
  }
  return flag >= 0;
}

void CvodeSolver::restart() {
  CVodeReInit(impl_->mem, t_, impl_->y);
}

long CvodeSolver::steps() const {
  long n = 0;
  CVodeGetNumSteps(impl_->mem, &n);
  return n;
}

}  // namespace fjr
