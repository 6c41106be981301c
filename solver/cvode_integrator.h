#pragma once

/// @file
/// SegmentIntegrator on SUNDIALS CVODE: Adams (fixed-point iteration) or BDF (Newton with a
/// dense direct linear solver), restarted with CVodeReInit at every segment.

#include <string>

#include <sundials/sundials_context.hpp>

#include "hytrack/solver/segment_integrator.h"
#include "hytrack/solver/simulator_options.h"
#include "hytrack/solver/sundials_handles.h"

namespace hytrack {

class CvodeIntegrator final : public SegmentIntegrator {
 public:
  /// Creates CVODE for `system` at (t0, y0) with options' method, tolerances and step limits.
  /// `t_end` is the run's horizon, CVODE's tout (its initial-step estimate looks at it).
  /// @throws SundialsError when a SUNDIALS call fails.
  CvodeIntegrator(const SegmentSystem& system, const SimulatorOptions& options, double t0,
                  const double* y0, double t_end);

  void Restart(double t, const double* y, double stop_time) override;
  int Step(double* t, double* y) override;
  void RootsFound(int* found) const override;
  bool Dense(double t, double* y) const override;
  std::string LastError() const override { return error_; }
  void AddStatistics(SimulationStatistics* stats) const override;

 private:
  static int RightHandSide(sunrealtype t, N_Vector y, N_Vector ydot, void* data);
  static int RootFunctions(sunrealtype t, N_Vector y, sunrealtype* g, void* data);
  static void OnError(int code, const char* module, const char* function, char* msg, void* data);
  // CVODE's counters since the last (re)initialisation; CVodeReInit zeroes them, so Restart
  // adds them to totals_ first.
  SimulationStatistics Counters() const;

  const SegmentSystem system_;
  const SimulatorOptions options_;
  const double t_end_;
  sundials::Context context_;  // declared first: the objects below use it
  NVectorPtr y_;
  NVectorPtr dky_;
  CvodeMemory cvode_;
  SunMatrixPtr matrix_;
  SunLinearSolverPtr linear_solver_;
  SunNonlinearSolverPtr nonlinear_solver_;
  SimulationStatistics totals_;
  std::string error_;  // CVODE's last error message
};

}  // namespace hytrack
