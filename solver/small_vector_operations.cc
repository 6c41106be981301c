#include "hytrack/solver/small_vector_operations.h"

#include <cmath>

#include <nvector/nvector_serial.h>

namespace hytrack {
namespace {

// Each function below performs, element for element, the operations NVECTOR_SERIAL performs
// for the same arguments, in the same order, so that CVODE's results do not change by a bit
// (the golden outputs and the sweeps are compared byte for byte). Only the overhead differs.

inline sunindextype Length(N_Vector v) { return NV_LENGTH_S(v); }
inline sunrealtype* Data(N_Vector v) { return NV_DATA_S(v); }

// y ← a x + y, with a = ±1 as a sum or a difference.
inline void Axpy(sunrealtype a, const sunrealtype* x, sunrealtype* y, sunindextype n) {
  if (a == 1.0) {
    for (sunindextype i = 0; i < n; ++i) y[i] += x[i];
  } else if (a == -1.0) {
    for (sunindextype i = 0; i < n; ++i) y[i] -= x[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) y[i] += a * x[i];
  }
}

void LinearSum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const sunindextype n = Length(x);
  if (b == 1.0 && z == y) return Axpy(a, Data(x), Data(y), n);
  if (a == 1.0 && z == x) return Axpy(b, Data(y), Data(x), n);
  const sunrealtype* xd = Data(x);
  const sunrealtype* yd = Data(y);
  sunrealtype* zd = Data(z);
  if (a == 1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
    return;
  }
  if (a == 1.0 && b == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] - yd[i];
    return;
  }
  if (a == -1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = yd[i] - xd[i];
    return;
  }
  if (a == 1.0 || b == 1.0) {  // (c v1) + v2, c the other coefficient
    const bool a_one = a == 1.0;
    const sunrealtype c = a_one ? b : a;
    const sunrealtype* v1 = a_one ? yd : xd;
    const sunrealtype* v2 = a_one ? xd : yd;
    for (sunindextype i = 0; i < n; ++i) zd[i] = (c * v1[i]) + v2[i];
    return;
  }
  if (a == -1.0 || b == -1.0) {  // (c v1) − v2
    const bool a_minus = a == -1.0;
    const sunrealtype c = a_minus ? b : a;
    const sunrealtype* v1 = a_minus ? yd : xd;
    const sunrealtype* v2 = a_minus ? xd : yd;
    for (sunindextype i = 0; i < n; ++i) zd[i] = (c * v1[i]) - v2[i];
    return;
  }
  if (a == b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
    return;
  }
  if (a == -b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
    return;
  }
  for (sunindextype i = 0; i < n; ++i) zd[i] = (a * xd[i]) + (b * yd[i]);
}

void Scale(sunrealtype c, N_Vector x, N_Vector z) {
  const sunindextype n = Length(x);
  sunrealtype* zd = Data(z);
  if (z == x) {
    for (sunindextype i = 0; i < n; ++i) zd[i] *= c;
    return;
  }
  const sunrealtype* xd = Data(x);
  if (c == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i];
  } else if (c == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = -xd[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
  }
}

sunrealtype WeightedSquareSum(N_Vector x, N_Vector w) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  const sunrealtype* wd = Data(w);
  sunrealtype sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    const sunrealtype p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}

sunrealtype WeightedRmsNorm(N_Vector x, N_Vector w) {
  const sunrealtype mean = WeightedSquareSum(x, w) / static_cast<sunrealtype>(Length(x));
  return mean <= 0.0 ? 0.0 : std::sqrt(mean);  // SUNRsqrt
}

// SUNDIALS' fallback without a fused operation: z = c_0 X_0 (N_VScale), then z += c_i X_i
// (N_VLinearSum(c_i, X_i, 1, z, z), an axpy).
int LinearCombination(int nvec, sunrealtype* c, N_Vector* X, N_Vector z) {
  Scale(c[0], X[0], z);
  for (int i = 1; i < nvec; ++i) Axpy(c[i], Data(X[i]), Data(z), Length(z));
  return 0;
}

// The fallback: Z_i = a_i x + Y_i (N_VLinearSum(a_i, x, 1, Y_i, Z_i)) for each i.
int ScaleAddMulti(int nvec, sunrealtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  for (int i = 0; i < nvec; ++i) LinearSum(a[i], x, 1.0, Y[i], Z[i]);
  return 0;
}

}  // namespace

void UseSmallVectorOperations(N_Vector v) {
  v->ops->nvlinearsum = &LinearSum;
  v->ops->nvscale = &Scale;
  v->ops->nvwrmsnorm = &WeightedRmsNorm;
  v->ops->nvwsqrsumlocal = &WeightedSquareSum;
  v->ops->nvlinearcombination = &LinearCombination;
  v->ops->nvscaleaddmulti = &ScaleAddMulti;
}

}  // namespace hytrack
