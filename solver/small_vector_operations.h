#pragma once

/// @file
/// Tighter versions of the serial N_Vector operations CVODE calls most, for the short state
/// vectors of this project (4 components for the 1-DOF extended system (6), 2n or 4n in n DOF).

#include <sundials/sundials_nvector.h>

namespace hytrack {

/// Replaces, in `v`'s operation table, N_VLinearSum, N_VScale, N_VWrmsNorm and its local sum
/// N_VWSqrSumLocal by functions that compute the same values bit for bit (the same case
/// analysis as NVECTOR_SERIAL's: axpy when z aliases y with b = 1, sums and differences for
/// coefficients ±1, c(x ± y) for a = ±b, then (a x) + (b y); element by element, in the same
/// order), with less overhead per call. CVODE's Nordsieck predictor alone takes q(q + 1)/2 such
/// sums per step at order q, and on four components NVECTOR_SERIAL's per-call dispatch and
/// loop set-up cost more than the arithmetic (callgrind: the sums were 23 % of an Adams run).
/// N_VLinearCombination and N_VScaleAddMulti get the composition SUNDIALS' generic fallbacks
/// perform (a scale, then axpys; a linear sum per vector), so their values are unchanged too.
/// Clones (CVODE's work vectors) copy the table. `v` is a serial vector.
void UseSmallVectorOperations(N_Vector v);

}  // namespace hytrack
