#include "hytrack/solver/cvode_integrator.h"

#include <algorithm>
#include <stdexcept>

#include <cvode/cvode.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "hytrack/solver/small_vector_operations.h"

namespace hytrack {
namespace {

void AddCounters(const SimulationStatistics& from, SimulationStatistics* to) {
  to->steps += from.steps;
  to->rhs_evals += from.rhs_evals;
  to->root_evals += from.root_evals;
  to->error_test_failures += from.error_test_failures;
  to->nonlinear_convergence_failures += from.nonlinear_convergence_failures;
}

}  // namespace

CvodeIntegrator::CvodeIntegrator(const SegmentSystem& system, const SimulatorOptions& options,
                                 double t0, const double* y0, double t_end)
    : system_(system), options_(options), t_end_(t_end) {
  const int n = system_.size;
  y_.reset(N_VNew_Serial(n, context_));
  dky_.reset(N_VNew_Serial(n, context_));
  if (!y_ || !dky_) throw std::runtime_error("N_VNew_Serial failed");
  UseSmallVectorOperations(y_.get());  // before CVODE and its solver clone it
  UseSmallVectorOperations(dky_.get());  // the dense output's (CVodeGetDky's linear combination)
  std::copy(y0, y0 + n, N_VGetArrayPointer(y_.get()));
  const int lmm = options_.method == IntegrationMethod::kBdf ? CV_BDF : CV_ADAMS;
  cvode_.reset(CVodeCreate(lmm, context_));
  if (!cvode_) throw std::runtime_error("CVodeCreate failed");
  void* mem = cvode_.get();
  CheckCvode(CVodeInit(mem, &CvodeIntegrator::RightHandSide, t0, y_.get()), "CVodeInit");
  CheckCvode(CVodeSetUserData(mem, this), "CVodeSetUserData");
  // CVODE's own messages go into the run's failure message instead of stderr.
  CheckCvode(CVodeSetErrHandlerFn(mem, &CvodeIntegrator::OnError, this), "CVodeSetErrHandlerFn");
  CheckCvode(CVodeSStolerances(mem, options_.rtol, options_.atol), "CVodeSStolerances");
  if (options_.max_step > 0.0) CheckCvode(CVodeSetMaxStep(mem, options_.max_step), "CVodeSetMaxStep");
  if (options_.min_step > 0.0) CheckCvode(CVodeSetMinStep(mem, options_.min_step), "CVodeSetMinStep");
  const int num_roots = static_cast<int>(system_.root_directions.size());
  CheckCvode(CVodeRootInit(mem, num_roots, &CvodeIntegrator::RootFunctions), "CVodeRootInit");
  std::vector<int> directions = system_.root_directions;
  CheckCvode(CVodeSetRootDirection(mem, directions.data()), "CVodeSetRootDirection");
  CheckCvode(CVodeSetNoInactiveRootWarn(mem), "CVodeSetNoInactiveRootWarn");
  if (options_.method == IntegrationMethod::kBdf) {
    matrix_.reset(SUNDenseMatrix(n, n, context_));
    linear_solver_.reset(SUNLinSol_Dense(y_.get(), matrix_.get(), context_));
    if (!matrix_ || !linear_solver_) throw std::runtime_error("dense linear solver creation failed");
    CheckCvode(CVodeSetLinearSolver(mem, linear_solver_.get(), matrix_.get()),
               "CVodeSetLinearSolver");
  } else {
    // Adams for non-stiff problems: functional (fixed-point) iteration, no Jacobian.
    nonlinear_solver_.reset(SUNNonlinSol_FixedPoint(y_.get(), 0, context_));
    if (!nonlinear_solver_) throw std::runtime_error("SUNNonlinSol_FixedPoint failed");
    CheckCvode(CVodeSetNonlinearSolver(mem, nonlinear_solver_.get()), "CVodeSetNonlinearSolver");
  }
}

int CvodeIntegrator::RightHandSide(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
  const SegmentSystem& s = static_cast<CvodeIntegrator*>(data)->system_;
  return s.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), s.data);
}

int CvodeIntegrator::RootFunctions(sunrealtype t, N_Vector y, sunrealtype* g, void* data) {
  const SegmentSystem& s = static_cast<CvodeIntegrator*>(data)->system_;
  return s.roots(t, N_VGetArrayPointer(y), g, s.data);
}

void CvodeIntegrator::OnError(int /*code*/, const char* /*module*/, const char* function,
                              char* msg, void* data) {
  static_cast<CvodeIntegrator*>(data)->error_ = std::string(function) + ": " + msg;
}

void CvodeIntegrator::Restart(double t, const double* y, double stop_time) {
  std::copy(y, y + system_.size, N_VGetArrayPointer(y_.get()));
  AddCounters(Counters(), &totals_);
  void* mem = cvode_.get();
  // Every segment restarts CVODE: the state may have jumped and the right-hand side changed.
  CheckCvode(CVodeReInit(mem, t, y_.get()), "CVodeReInit");
  CheckCvode(CVodeSetStopTime(mem, stop_time), "CVodeSetStopTime");
}

int CvodeIntegrator::Step(double* t, double* y) {
  // One step towards the horizon; the stop time set by Restart ends the segment.
  const int flag = CVode(cvode_.get(), t_end_, y_.get(), t, CV_ONE_STEP);
  if (flag >= 0) std::copy(N_VGetArrayPointer(y_.get()), N_VGetArrayPointer(y_.get()) + system_.size, y);
  return flag;
}

void CvodeIntegrator::RootsFound(int* found) const {
  CheckCvode(CVodeGetRootInfo(cvode_.get(), found), "CVodeGetRootInfo");
}

bool CvodeIntegrator::Dense(double t, double* y) const {
  if (CVodeGetDky(cvode_.get(), t, 0, dky_.get()) != CV_SUCCESS) return false;
  std::copy(N_VGetArrayPointer(dky_.get()), N_VGetArrayPointer(dky_.get()) + system_.size, y);
  return true;
}

SimulationStatistics CvodeIntegrator::Counters() const {
  void* mem = cvode_.get();
  long steps = 0, rhs = 0, lin_rhs = 0, roots = 0, etf = 0, ncf = 0;
  CVodeGetNumSteps(mem, &steps);
  CVodeGetNumRhsEvals(mem, &rhs);
  CVodeGetNumGEvals(mem, &roots);
  CVodeGetNumErrTestFails(mem, &etf);
  CVodeGetNumNonlinSolvConvFails(mem, &ncf);
  if (options_.method == IntegrationMethod::kBdf) CVodeGetNumLinRhsEvals(mem, &lin_rhs);
  SimulationStatistics c;
  c.steps = steps;
  c.rhs_evals = rhs + lin_rhs;
  c.root_evals = roots;
  c.error_test_failures = etf;
  c.nonlinear_convergence_failures = ncf;
  return c;
}

void CvodeIntegrator::AddStatistics(SimulationStatistics* stats) const {
  AddCounters(totals_, stats);
  AddCounters(Counters(), stats);
}

}  // namespace hytrack
