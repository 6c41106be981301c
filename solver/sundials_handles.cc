#include "hytrack/solver/sundials_handles.h"

#include <cstdlib>

#include <cvode/cvode.h>

namespace hytrack {

std::string CvodeFlagName(int flag) {
  char* name = CVodeGetReturnFlagName(flag);  // malloc'ed by SUNDIALS
  std::string result = name != nullptr ? name : "UNKNOWN";
  std::free(name);
  return result;
}

SundialsError::SundialsError(const std::string& function, int flag)
    : std::runtime_error(function + " failed with " + CvodeFlagName(flag)),
      flag_(flag),
      flag_name_(CvodeFlagName(flag)) {}

void CheckCvode(int flag, const char* function) {
  if (flag < 0) throw SundialsError(function, flag);
}

void CvodeMemoryDeleter::operator()(void* memory) const { CVodeFree(&memory); }

}  // namespace hytrack
