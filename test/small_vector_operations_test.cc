// UseSmallVectorOperations against NVECTOR_SERIAL itself: for every case of the coefficients
// (±1, equal, opposite, 0, other) and of aliasing (z = x, z = y), for the vector lengths of
// this project's states, the replaced operations give NVECTOR_SERIAL's values bit for bit.

#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.hpp>

#include "hytrack/solver/small_vector_operations.h"

namespace hytrack {
namespace {

struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
using Vector = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;

// Two vectors with the same contents, one with NVECTOR_SERIAL's operations, one with ours.
struct Pair {
  Vector serial, small;
};

class SmallVectorOperations : public ::testing::TestWithParam<int> {
 protected:
  Pair Make(std::mt19937& rng) {
    const int n = GetParam();
    Pair p{Vector(N_VNew_Serial(n, context_)), Vector(N_VNew_Serial(n, context_))};
    UseSmallVectorOperations(p.small.get());
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (int i = 0; i < n; ++i) NV_Ith_S(p.serial.get(), i) = NV_Ith_S(p.small.get(), i) = u(rng) * std::pow(10.0, u(rng));
    return p;
  }
  static void ExpectBitwiseEqual(const Pair& p) {
    const int n = static_cast<int>(NV_LENGTH_S(p.serial.get()));
    EXPECT_EQ(std::memcmp(NV_DATA_S(p.serial.get()), NV_DATA_S(p.small.get()), sizeof(double) * n), 0);
  }
  sundials::Context context_;
};

TEST_P(SmallVectorOperations, GiveTheSerialVectorsValuesBitForBit) {
  std::mt19937 rng(7);
  const std::vector<double> coefficients = {1.0, -1.0, 0.0, 2.5, -2.5, 1.0 / 3.0, -0.7};
  for (double a : coefficients) {
    for (double b : coefficients) {
      for (int alias = 0; alias < 3; ++alias) {  // z separate, z = y, z = x
        Pair x = Make(rng), y = Make(rng), z = Make(rng);
        N_Vector zs = alias == 1 ? y.serial.get() : alias == 2 ? x.serial.get() : z.serial.get();
        N_Vector zm = alias == 1 ? y.small.get() : alias == 2 ? x.small.get() : z.small.get();
        N_VLinearSum(a, x.serial.get(), b, y.serial.get(), zs);
        N_VLinearSum(a, x.small.get(), b, y.small.get(), zm);
        SCOPED_TRACE(::testing::Message() << "a = " << a << ", b = " << b << ", alias " << alias);
        ExpectBitwiseEqual(x);
        ExpectBitwiseEqual(y);
        ExpectBitwiseEqual(z);
      }
    }
    for (int alias = 0; alias < 2; ++alias) {  // N_VScale, z separate or z = x
      Pair x = Make(rng), z = Make(rng);
      N_VScale(a, x.serial.get(), alias ? x.serial.get() : z.serial.get());
      N_VScale(a, x.small.get(), alias ? x.small.get() : z.small.get());
      ExpectBitwiseEqual(x);
      ExpectBitwiseEqual(z);
    }
  }
  for (int k = 0; k < 20; ++k) {
    Pair x = Make(rng), w = Make(rng);
    const double serial = N_VWrmsNorm(x.serial.get(), w.serial.get());
    const double small = N_VWrmsNorm(x.small.get(), w.small.get());
    EXPECT_EQ(std::memcmp(&serial, &small, sizeof serial), 0) << serial << " " << small;
  }
  // The fused operations against SUNDIALS' own fallbacks (a serial vector has none by default):
  // N_VLinearCombination, z separate or z = X_0, and N_VScaleAddMulti, Z separate or Z = Y.
  for (int nvec = 1; nvec <= 6; ++nvec) {
    for (int alias = 0; alias < 2; ++alias) {
      std::vector<Pair> X;
      std::vector<double> c;
      for (int i = 0; i < nvec; ++i) {
        X.push_back(Make(rng));
        c.push_back(coefficients[static_cast<std::size_t>(i) % coefficients.size()]);
      }
      Pair z = Make(rng);
      std::vector<N_Vector> xs, xm;
      for (Pair& p : X) {
        xs.push_back(p.serial.get());
        xm.push_back(p.small.get());
      }
      N_VLinearCombination(nvec, c.data(), xs.data(), alias ? xs[0] : z.serial.get());
      N_VLinearCombination(nvec, c.data(), xm.data(), alias ? xm[0] : z.small.get());
      for (const Pair& p : X) ExpectBitwiseEqual(p);
      ExpectBitwiseEqual(z);
    }
    for (int alias = 0; alias < 2; ++alias) {
      Pair x = Make(rng);
      std::vector<Pair> Y, Z;
      std::vector<N_Vector> ys, ym, zs, zm;
      std::vector<double> a;
      for (int i = 0; i < nvec; ++i) {
        Y.push_back(Make(rng));
        Z.push_back(Make(rng));
        a.push_back(coefficients[static_cast<std::size_t>(i + 1) % coefficients.size()]);
        ys.push_back(Y.back().serial.get());
        ym.push_back(Y.back().small.get());
        zs.push_back(alias ? ys.back() : Z.back().serial.get());
        zm.push_back(alias ? ym.back() : Z.back().small.get());
      }
      N_VScaleAddMulti(nvec, a.data(), x.serial.get(), ys.data(), alias ? ys.data() : zs.data());
      N_VScaleAddMulti(nvec, a.data(), x.small.get(), ym.data(), alias ? ym.data() : zm.data());
      for (const Pair& p : Y) ExpectBitwiseEqual(p);
      for (const Pair& p : Z) ExpectBitwiseEqual(p);
    }
  }
}

// 2: n = 1 with the closed-form reference; 4: the extended system (6); 6, 16: n-DOF states.
INSTANTIATE_TEST_SUITE_P(Lengths, SmallVectorOperations, ::testing::Values(2, 4, 6, 16));

}  // namespace
}  // namespace hytrack
