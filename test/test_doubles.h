#pragma once

// What the simulator's tests share: tight solver options, the paper's plant and reference, small
// laws with closed-form behaviour, and accessors of the 1-DOF arc as the paper's (x1, x2).

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "hytrack/controllers/controller_registry.h"
#include "hytrack/controllers/tracking_evaluation.h"
#include "hytrack/controllers/tracking_law.h"
#include "hytrack/models/paper_example.h"
#include "hytrack/models/one_dof_plant.h"
#include "hytrack/models/periodic_impacting_reference.h"
#include "hytrack/models/standard_force.h"
#include "hytrack/models/force.h"
#include "hytrack/solver/hybrid_arc.h"
#include "hytrack/solver/hybrid_problem.h"
#include "hytrack/solver/simulator_options.h"

namespace hytrack::testing {

/// `method` at rtol = atol = 1e-12 with an output grid of `output_dt` (0: none): the options of
/// the closed-form tests.
inline SimulatorOptions TightOptions(IntegrationMethod method = IntegrationMethod::kAdams, double output_dt = 0.0) {
  SimulatorOptions o;
  o.method = method;
  o.rtol = 1e-12;
  o.atol = 1e-12;
  o.output_dt = output_dt;
  return o;
}

/// rtol = atol = 1e-11 on a 0.01 s grid: the options of the n-DOF tests.
inline SimulatorOptions Tight(IntegrationMethod method = IntegrationMethod::kAdams) {
  SimulatorOptions o;
  o.method = method;
  o.rtol = 1e-11;
  o.atol = 1e-11;
  o.output_dt = 0.01;
  return o;
}

inline Eigen::VectorXd Vec1(double x) { return Eigen::VectorXd::Constant(1, x); }
inline Eigen::VectorXd Vec2(double a, double b) { return (Eigen::VectorXd(2) << a, b).finished(); }

/// The paper's plant (1) under gravity G with restitution ε.
inline std::shared_ptr<const OneDofPlant> GravityPlant(double eps, double G = 10.0) {
  return std::make_shared<OneDofPlant>(std::make_shared<StandardForce>(StandardForce::Gravity(G)), eps);
}

/// The plant's (x1, x2) and the reference's (r1, r2) of a row of a 1-DOF arc.
inline State X(const ArcSample& s) { return State(s.q(0), s.v(0)); }
inline State R(const ArcSample& s) { return State(s.r_q(0), s.r_v(0)); }
/// The same of an event's copies.
inline State X(const ExtendedState& s) { return State(s.q(0), s.v(0)); }
inline State R(const ExtendedState& s) { return State(s.r_q(0), s.r_v(0)); }

/// The 1-DOF problem of `plant` under `law` from x0 over [0, t_end], without a reference unless
/// one is given (then integrated from r0).
inline HybridProblem OneDofProblem(std::shared_ptr<const MechanicalModel> plant, std::shared_ptr<const TrackingLaw> law,
                                   State x0, double t_end, std::shared_ptr<const Reference> reference = nullptr,
                                   State r0 = State(0.0, 0.0)) {
  HybridProblem p;
  p.model = std::move(plant);
  p.law = std::move(law);
  p.q0 = Vec1(x0(0));
  p.v0 = Vec1(x0(1));
  p.t_end = t_end;
  if (reference) {
    p.reference = std::move(reference);
    p.reference_source = ReferenceSource::kIntegrated;
    p.r_q0 = Vec1(r0(0));
    p.r_v0 = Vec1(r0(1));
  }
  return p;
}

/// x(t0) and r(t0) of a 1-DOF problem or scenario.
template <typename Problem>
void SetX0(Problem* p, const State& x0) {
  p->q0 = Vec1(x0(0));
  p->v0 = Vec1(x0(1));
}
template <typename Problem>
void SetR0(Problem* p, const State& r0) {
  p->r_q0 = Vec1(r0(0));
  p->r_v0 = Vec1(r0(1));
}

/// A registered law ("pd", "ideal", "dissipative", …) on the paper's plant with its matched gains.
inline std::shared_ptr<const TrackingLaw> PaperLaw(const std::string& name = "dissipative",
                                                   const PaperExample& ex = PaperExample()) {
  return ControllerRegistry::BuiltIn().Create(name, LawSetup::OneDof(ex.MakePlant(), ex.MatchedGains()));
}

/// The paper's Section V problem under `law`: the plant (1), the reference (14)–(15) from
/// r(0) = (0, v) (integrated, or its closed form), x(0) = (2, 10), t ∈ [0, 30].
inline HybridProblem PaperProblem(const std::string& law = "dissipative",
                                  ReferenceSource source = ReferenceSource::kIntegrated,
                                  const PaperExample& ex = PaperExample()) {
  HybridProblem p;
  p.model = ex.MakePlant();
  p.reference = ex.MakeTrackedReference();
  p.reference_source = source;
  SetR0(&p, ex.ReferenceStart());
  p.law = PaperLaw(law, ex);
  SetX0(&p, ex.x0);
  p.t_end = ex.t_end;
  return p;
}

/// The paper's yardstick: d_ε with the plant's ε at q* = 0 and V with the paper's P.
inline TrackingYardstick PaperYardstick(const PaperExample& ex = PaperExample()) {
  return TrackingYardstick::For(ex.MakePlant(), Vec1(0.0), ex.gains.P);
}

/// u = 0: the plant alone under its own dynamics.
class ZeroLaw final : public TrackingLaw {
 public:
  std::string Name() const override { return "zero"; }
  bool NeedsReference() const override { return false; }
  bool IsAffine() const override { return true; }
  void Control(const LawInput&, int, Eigen::Ref<Eigen::VectorXd> u) const override { u.setZero(); }
};

/// Bang-bang on a switching function: mode 0 (s ≥ 0) applies u0, mode 1 (s < 0) applies u1,
/// with s = x1 − level (on_velocity = false) or s = x2 (on_velocity = true).
class BangBangLaw final : public TrackingLaw {
 public:
  BangBangLaw(double level, double u0, double u1, bool on_velocity = false)
      : level_(level), u0_(u0), u1_(u1), on_velocity_(on_velocity) {}
  std::string Name() const override { return "bang-bang"; }
  bool NeedsReference() const override { return false; }
  bool IsAffine() const override { return true; }  // constant in each mode
  int NumSwitchingFunctions() const override { return 1; }
  void SwitchingFunctions(const LawInput& in, double* s) const override {
    s[0] = on_velocity_ ? in.v(0) : in.q(0) - level_;
  }
  int ModeFromSigns(const int* signs) const override { return signs[0] >= 0 ? 0 : 1; }
  void Control(const LawInput&, int mode, Eigen::Ref<Eigen::VectorXd> u) const override {
    u(0) = mode == 0 ? u0_ : u1_;
  }

 private:
  double level_, u0_, u1_;
  bool on_velocity_;
};

/// A relay on the surface s = (x1 − level) + x2 (+ cubic · (x1 − level)³): mode 0 (s ≥ 0)
/// applies −u_max, mode 1 applies +u_max, and ṡ along any field is given (SwitchingRates), so its
/// sliding motions can be continued. On the surface the plant ẍ = c + u slides with
/// x2 = −(x1 − level) (cubic = 0; a cubic surface is not quadratic in the state, on purpose).
class RelayLaw final : public TrackingLaw {
 public:
  RelayLaw(double level, double u_max, double cubic = 0.0) : level_(level), u_max_(u_max), cubic_(cubic) {}
  std::string Name() const override { return "relay"; }
  bool NeedsReference() const override { return false; }
  bool IsAffine() const override { return true; }
  int NumSwitchingFunctions() const override { return 1; }
  void SwitchingFunctions(const LawInput& in, double* s) const override {
    const double e = in.q(0) - level_;
    s[0] = e + in.v(0) + cubic_ * e * e * e;
  }
  bool SwitchingRates(const LawInput& in, const ConstVectorRef& a, double* s_dot) const override {
    const double e = in.q(0) - level_;
    s_dot[0] = in.v(0) * (1.0 + 3.0 * cubic_ * e * e) + a(0);
    return true;
  }
  int ModeFromSigns(const int* signs) const override { return signs[0] >= 0 ? 0 : 1; }
  void Control(const LawInput&, int mode, Eigen::Ref<Eigen::VectorXd> u) const override {
    u(0) = mode == 0 ? -u_max_ : u_max_;
  }

 private:
  double level_, u_max_, cubic_;
};

/// u(t) as a function of the model, t and the plant only: open-loop inputs and joint-space PDs.
class PlantLaw final : public TrackingLaw {
 public:
  using Function =
      std::function<Eigen::VectorXd(const MechanicalModel&, double, const Eigen::VectorXd&, const Eigen::VectorXd&)>;
  explicit PlantLaw(Function f) : f_(std::move(f)) {}
  std::string Name() const override { return "plant-law"; }
  bool NeedsReference() const override { return false; }
  void Control(const LawInput& in, int, Eigen::Ref<Eigen::VectorXd> u) const override {
    u = f_(in.model, in.t, in.q, in.v);
  }

 private:
  Function f_;
};

/// The generated periodic reference with impacts at q_impact.
inline std::shared_ptr<const PeriodicImpactingReference> AnyReference(std::shared_ptr<const MechanicalModel> model,
                                                                     Eigen::VectorXd q_impact, Eigen::VectorXd v_pre,
                                                                     double period) {
  PeriodicReferenceOptions o;
  o.q_impact = std::move(q_impact);
  o.v_pre = std::move(v_pre);
  o.period = period;
  return std::make_shared<PeriodicImpactingReference>(model, o);
}

}  // namespace hytrack::testing
