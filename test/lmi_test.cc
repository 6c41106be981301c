// Theorem 2's LMI (13) and the synthesis of P.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "hytrack/controllers/lmi.h"

namespace hytrack {
namespace {

// By hand: with A = [[0,1],[-0.2,-0.4]] and Q = 0.5 I, AᵀP + PA = −Q gives p12 = 1.25,
// p22 = (2 p12 + 0.5)/0.8 = 3.75 and p11 = 0.4 p12 + 0.2 p22 = 1.25: the paper's P.
TEST(Lmi, SynthesisGivesThePapersP) {
  const Eigen::Matrix2d P = SynthesizeLyapunovMatrix(0.2, 0.4, 0.5 * Eigen::Matrix2d::Identity());
  Eigen::Matrix2d expected;
  expected << 1.25, 1.25, 1.25, 3.75;
  EXPECT_LT((P - expected).cwiseAbs().maxCoeff(), 1e-12) << P;
}

TEST(Lmi, PapersPSatisfiesTheoremTwoWithItsDecayRate) {
  Eigen::Matrix2d P;
  P << 1.25, 1.25, 1.25, 3.75;
  const LmiReport report = CheckTheoremTwo(P, 0.2, 0.4);
  EXPECT_TRUE(report.Holds()) << report.Describe();
  EXPECT_NEAR(report.lmi_max_eigenvalue, -0.5, 1e-12);  // PA + AᵀP = −0.5 I
  // V̇ = −0.5|e|² ≤ −(0.5/λ_max(P)) V, λ_max(P) = (5 + √12.5)/2.
  EXPECT_NEAR(report.decay_rate, 0.5 / ((5.0 + std::sqrt(12.5)) / 2.0), 1e-12);
}

TEST(Lmi, SynthesizedPSatisfiesTheLyapunovEquationForOtherGains) {
  for (double kp : {0.05, 1.0, 30.0}) {
    for (double kd : {0.1, 2.0, 15.0}) {
      Eigen::Matrix2d Q;
      Q << 2.0, 0.3, 0.3, 1.0;
      const Eigen::Matrix2d P = SynthesizeLyapunovMatrix(kp, kd, Q);
      const Eigen::Matrix2d A = ErrorDynamicsMatrix(kp, kd);
      EXPECT_LT((A.transpose() * P + P * A + Q).cwiseAbs().maxCoeff(), 1e-9 * P.norm());
      EXPECT_TRUE(CheckTheoremTwo(P, kp, kd).Holds());
    }
  }
}

TEST(Lmi, ViolationsAreReported) {
  Eigen::Matrix2d P = Eigen::Matrix2d::Identity();
  // P = I: PA + AᵀP = [[0, 1−kp], [1−kp, −2kd]] is indefinite unless kp = 1.
  EXPECT_FALSE(CheckTheoremTwo(P, 0.2, 0.4).Holds());
  Eigen::Matrix2d indefinite;
  indefinite << 1.0, 2.0, 2.0, 1.0;
  const LmiReport r = CheckTheoremTwo(indefinite, 0.2, 0.4);
  EXPECT_FALSE(r.p_positive_definite);
  EXPECT_NE(r.Describe().find("NO"), std::string::npos);
  EXPECT_THROW(SynthesizeLyapunovMatrix(-1.0, 0.4, Eigen::Matrix2d::Identity()),
               std::invalid_argument);
}

}  // namespace
}  // namespace hytrack
