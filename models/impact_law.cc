#include "hytrack/models/impact_law.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "hytrack/models/validation.h"

namespace hytrack {
namespace {

// |W| at or below this is a vanishing constraint gradient: the impact's normal is undefined.
constexpr double kZeroGradient = 1e-12;

// Whether M is square, not empty, finite and symmetric: what CheckMassMatrix asks besides the
// factor's success.
bool IsSymmetricFinite(const Eigen::MatrixXd& M) {
  if (M.rows() != M.cols() || M.rows() == 0 || !M.allFinite()) return false;
  return (M - M.transpose()).cwiseAbs().maxCoeff() <= 1e-10 * M.cwiseAbs().maxCoeff();
}

// M(q) and its Cholesky factor into *M and *llt (their storage reused), or a refusal naming q.
// Called on every right-hand side: M is factored once, and the message (q formatted) is built
// only when M fails a rule.
void FactorInto(const MechanicalModel& model, const Eigen::VectorXd& q, Eigen::MatrixXd* M,
                Eigen::LLT<Eigen::MatrixXd>* llt) {
  model.CalcMassMatrix(q, M);
  const bool shaped = IsSymmetricFinite(*M);
  if (shaped) llt->compute(*M);
  if (!shaped || llt->info() != Eigen::Success) {
    std::string error;
    CheckMassMatrix(*M, "M(q) at q = " + FormatVector(q), &error);
    throw std::invalid_argument(error);
  }
}

Eigen::LLT<Eigen::MatrixXd> Factor(const MechanicalModel& model, const Eigen::VectorXd& q) {
  Eigen::MatrixXd M;
  Eigen::LLT<Eigen::MatrixXd> llt;
  FactorInto(model, q, &M, &llt);
  return llt;
}

}  // namespace

bool CheckMassMatrix(const Eigen::MatrixXd& M, const std::string& where, std::string* error) {
  auto fail = [&](const std::string& rule) {
    if (error != nullptr) *error = where + ". Violated constraint: " + rule + ".";
    return false;
  };
  if (M.rows() != M.cols() || M.rows() == 0) return fail("M is square and not empty");
  if (!M.allFinite()) return fail("M is finite");
  if (!IsSymmetricFinite(M)) return fail("M is symmetric");
  Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (llt.info() != Eigen::Success) return fail("M is positive definite");
  return true;
}

ImpactOutcome ApplyImpactLaw(const MechanicalModel& model, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& v_pre, double restitution) {
  const Eigen::LLT<Eigen::MatrixXd> llt = Factor(model, q);
  Eigen::RowVectorXd W;
  model.CalcGapJacobian(q, &W);
  const Eigen::VectorXd minv_wt = llt.solve(W.transpose());  // M⁻¹Wᵀ
  const double wmw = W.dot(minv_wt);                          // W M⁻¹Wᵀ > 0 unless W = 0
  if (!(W.norm() > kZeroGradient) || !(wmw > 0.0) || !std::isfinite(wmw)) {
    throw std::invalid_argument("the constraint gradient W = ∂g_N/∂q at q = " + FormatVector(q) + " is " +
                                FormatShortest(W.norm()) + " in norm. Violated constraint: W != 0 on the constraint (|W| > 1e-12).");
  }
  ImpactOutcome out;
  out.normal_velocity_pre = W.dot(v_pre);
  out.impulse = -(1.0 + restitution) * out.normal_velocity_pre / wmw;
  out.v_post = v_pre + out.impulse * minv_wt;
  out.normal_velocity_post = -restitution * out.normal_velocity_pre;
  out.energy_loss = (1.0 - restitution * restitution) * out.normal_velocity_pre * out.normal_velocity_pre / (2.0 * wmw);
  return out;
}

double ContactForce(const MechanicalModel& model, double t, const Eigen::VectorXd& q,
                    const Eigen::VectorXd& v, const Eigen::VectorXd& u) {
  const Eigen::LLT<Eigen::MatrixXd> llt = Factor(model, q);
  Eigen::RowVectorXd W;
  model.CalcGapJacobian(q, &W);
  Eigen::MatrixXd B;
  model.CalcInputMatrix(q, &B);
  Eigen::VectorXd h;
  model.CalcBiasTerm(t, q, v, &h);
  const double wmw = W.dot(llt.solve(W.transpose()));
  if (!(W.norm() > kZeroGradient) || !(wmw > 0.0)) {
    throw std::invalid_argument("the constraint gradient W at q = " + FormatVector(q) + ". Violated constraint: W != 0.");
  }
  return -(W.dot(llt.solve(B * u - h)) + model.CalcGapBias(q, v)) / wmw;
}

Eigen::VectorXd Acceleration(const MechanicalModel& model, double t, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& v, const Eigen::VectorXd& u, bool in_contact,
                             double* lambda) {
  AccelerationWorkspace workspace;
  Eigen::VectorXd a;
  Acceleration(model, t, q, v, u, in_contact, lambda, &workspace, &a);
  return a;
}

void Acceleration(const MechanicalModel& model, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                  const Eigen::VectorXd& u, bool in_contact, double* lambda, AccelerationWorkspace* ws,
                  Eigen::VectorXd* a) {
  FactorInto(model, q, &ws->M, &ws->llt);
  const Eigen::LLT<Eigen::MatrixXd>& llt = ws->llt;
  model.CalcInputMatrix(q, &ws->B);
  model.CalcBiasTerm(t, q, v, &ws->h);
  Eigen::VectorXd& force = ws->force;
  force = ws->B * u - ws->h;
  double l = 0.0;
  if (in_contact) {
    Eigen::RowVectorXd W;
    model.CalcGapJacobian(q, &W);
    const Eigen::VectorXd minv_wt = llt.solve(W.transpose());
    l = -(W.dot(llt.solve(force)) + model.CalcGapBias(q, v)) / W.dot(minv_wt);
    force += W.transpose() * l;
  }
  if (lambda != nullptr) *lambda = l;
  *a = llt.solve(force);
}

double KineticEnergy(const MechanicalModel& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  Eigen::MatrixXd M;
  model.CalcMassMatrix(q, &M);
  return 0.5 * v.dot(M * v);
}

void ProjectToImpactState(const MechanicalModel& model, Eigen::VectorXd* q, Eigen::VectorXd* v) {
  Eigen::RowVectorXd W;
  for (int k = 0; k < 50 && std::abs(model.CalcGap(*q)) > 1e-14; ++k) {
    model.CalcGapJacobian(*q, &W);
    *q -= W.transpose() * (model.CalcGap(*q) / W.squaredNorm());
  }
  model.CalcGapJacobian(*q, &W);
  if (W.dot(*v) > 0.0) *v = -*v;
}

}  // namespace hytrack
