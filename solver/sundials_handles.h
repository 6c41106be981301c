#pragma once

/// @file
/// RAII owners for the SUNDIALS objects the simulator creates, freed in reverse order of
/// creation by declaring them in creation order, and the one return-code check.

#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>

namespace hytrack {

/// A SUNDIALS call failed. what() names the function and CVODE's flag name.
class SundialsError : public std::runtime_error {
 public:
  /// `function` failed with return `flag` (its name from CvodeFlagName()).
  SundialsError(const std::string& function, int flag);
  int flag() const { return flag_; }
  const std::string& flag_name() const { return flag_name_; }

 private:
  int flag_;
  std::string flag_name_;
};

/// CVODE's name for a return flag, e.g. "CV_TOO_MUCH_WORK".
std::string CvodeFlagName(int flag);

/// Throws SundialsError when `flag` < 0.
void CheckCvode(int flag, const char* function);

/// Deleters for std::unique_ptr owners of SUNDIALS objects (RAII: CVodeFree, N_VDestroy, …).
struct CvodeMemoryDeleter {
  void operator()(void* memory) const;
};
struct NVectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct SunMatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct SunLinearSolverDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct SunNonlinearSolverDeleter {
  void operator()(SUNNonlinearSolver s) const { SUNNonlinSolFree(s); }
};

using CvodeMemory = std::unique_ptr<void, CvodeMemoryDeleter>;
using NVectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, NVectorDeleter>;
using SunMatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, SunMatrixDeleter>;
using SunLinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SunLinearSolverDeleter>;
using SunNonlinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, SunNonlinearSolverDeleter>;

}  // namespace hytrack
