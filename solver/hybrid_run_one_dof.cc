// The hybrid loop for models of one degree of freedom (the paper's plant (1)), whose terms are scalars.

#include "hytrack/solver/hybrid_run.h"
#include "hytrack/solver/hybrid_run_events-inl.h"
#include "hytrack/solver/hybrid_run_loop-inl.h"
#include "hytrack/solver/hybrid_run_sampling-inl.h"
#include "hytrack/solver/hybrid_run_segment-inl.h"

namespace hytrack {

template class HybridRun<1>;

}  // namespace hytrack
