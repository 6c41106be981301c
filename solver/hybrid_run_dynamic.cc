// The hybrid loop for models of any number of degrees of freedom, sized at run time.

#include "hytrack/solver/hybrid_run.h"
#include "hytrack/solver/hybrid_run_events-inl.h"
#include "hytrack/solver/hybrid_run_loop-inl.h"
#include "hytrack/solver/hybrid_run_sampling-inl.h"
#include "hytrack/solver/hybrid_run_segment-inl.h"

namespace hytrack {

template class HybridRun<Eigen::Dynamic>;

}  // namespace hytrack
