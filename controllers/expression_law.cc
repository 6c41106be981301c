#include "hytrack/controllers/expression_law.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <muParser.h>

#include "hytrack/controllers/lyapunov.h"
#include "hytrack/models/expression_error.h"
#include "hytrack/models/validation.h"

namespace hytrack {

bool ExpressionLawDefinition::IsValid(std::string* error) const {
  const std::string law = "law '" + name + "'";
  auto fail = [&](const std::string& field, const std::string& value, const std::string& rule) {
    if (error != nullptr) *error = law + ": " + field + " = " + value + ". Violated constraint: " + rule + ".";
    return false;
  };
  if (name.empty()) return fail("name", "''", "every law has a name");
  const std::size_t n = switching.size();
  if (n > 12) return fail("switching", std::to_string(n) + " functions", "at most 12");
  if (modes.empty()) return fail("modes", "[]", "at least one mode");
  for (std::size_t m = 0; m < modes.size(); ++m) {
    const std::string field = "modes[" + std::to_string(m) + "].signs";
    if (modes[m].signs.empty()) return fail(field, "[]", "at least one pattern");
    for (const std::string& p : modes[m].signs) {
      if (p.size() != n) {
        return fail(field, "'" + p + "'", "one of +, -, * per switching function (" + std::to_string(n) + ")");
      }
      for (char c : p) {
        if (c != '+' && c != '-' && c != '*') return fail(field, "'" + p + "'", "only +, - and *");
      }
    }
    const std::string control = "modes[" + std::to_string(m) + "].control";
    if (modes[m].control.empty()) return fail(control, "[]", "an expression per input");
    for (const std::string& c : modes[m].control) {
      if (c.empty()) return fail(control, "''", "an expression");
    }
    if (modes[m].control.size() != modes.front().control.size()) {
      return fail(control, std::to_string(modes[m].control.size()) + " expressions",
                  "as many as modes[0].control (" + std::to_string(modes.front().control.size()) + ")");
    }
  }
  for (unsigned combination = 0; combination < (1u << n); ++combination) {
    bool covered = false;
    for (const Mode& mode : modes) {
      for (const std::string& p : mode.signs) {
        bool match = true;
        for (std::size_t i = 0; i < n && match; ++i) {
          const char want = (combination >> i) & 1u ? '-' : '+';
          match = p[i] == '*' || p[i] == want;
        }
        covered = covered || match;
      }
    }
    if (!covered) {
      std::string signs;
      for (std::size_t i = 0; i < n; ++i) signs += (combination >> i) & 1u ? '-' : '+';
      return fail("modes", "no mode for the signs '" + signs + "'", "every combination of signs has a mode");
    }
  }
  std::string schedule;
  if (!breakpoints.IsValid(&schedule)) return fail("breakpoints", "", schedule);
  return true;
}

namespace {

double Floor(double a) { return std::floor(a); }
double Ceil(double a) { return std::ceil(a); }
double Mod(double a, double b) { return a - b * std::floor(a / b); }

}  // namespace

// The storage the parsers' variables are bound to, written before each evaluation.
struct ExpressionLaw::Variables {
  double t = 0.0;
  std::vector<double> q, v, r_q, r_v, r_a, M, h;
  double x1 = 0.0, x2 = 0.0, r1 = 0.0, r2 = 0.0, f_r = 0.0, f_x = 0.0, u_ff = 0.0, va = 0.0, vb = 0.0, vc = 0.0;
  Eigen::VectorXd h_r;  // h(t, r) for f_r and u_ff
};

std::string ExpressionLaw::VariableList(int n) {
  std::string list = "t, q1..q" + std::to_string(n) + ", v1.., r_q1.., r_v1.., r_a1.., M1_1.. (or M11..), h1.., kp, kd, eps";
  if (n == 1) list += ", x1, x2, r1, r2, f_x, f_r, u_ff, Va, Vb, Vc";
  return list + " and the constants";
}

ExpressionLaw::ExpressionLaw(std::shared_ptr<const ExpressionLawDefinition> definition, const ControllerGains& gains,
                             int n, int num_inputs)
    : definition_(std::move(definition)), gains_(gains), n_(n), m_(num_inputs), vars_(std::make_unique<Variables>()) {
  ThrowIfInvalid(gains_);
  std::string error;
  if (!definition_->IsValid(&error)) throw std::invalid_argument(error);
  if (static_cast<int>(definition_->modes.front().control.size()) != m_) {
    throw std::invalid_argument("law '" + definition_->name + "': modes[0].control = " +
                                std::to_string(definition_->modes.front().control.size()) +
                                " expressions. Violated constraint: one expression per input of the model (" +
                                std::to_string(m_) + ").");
  }
  const std::size_t size = static_cast<std::size_t>(n_);
  for (std::vector<double>* x : {&vars_->q, &vars_->v, &vars_->r_q, &vars_->r_v, &vars_->r_a, &vars_->h}) x->assign(size, 0.0);
  vars_->M.assign(size * size, 0.0);
  for (std::size_t i = 0; i < definition_->switching.size(); ++i) {
    switching_.push_back(MakeParser(definition_->switching[i], "switching[" + std::to_string(i) + "]"));
  }
  for (std::size_t m = 0; m < definition_->modes.size(); ++m) {
    controls_.emplace_back();
    const std::vector<std::string>& control = definition_->modes[m].control;
    for (std::size_t k = 0; k < control.size(); ++k) {
      const std::string where = "modes[" + std::to_string(m) + "].control" + (control.size() > 1 ? "[" + std::to_string(k) + "]" : "");
      controls_.back().push_back(MakeParser(control[k], where));
    }
  }
}

ExpressionLaw::~ExpressionLaw() = default;

std::unique_ptr<mu::Parser> ExpressionLaw::MakeParser(const std::string& expression, const std::string& where) {
  auto parser = std::make_unique<mu::Parser>();
  try {
    parser->DefineFun("floor", Floor);
    parser->DefineFun("ceil", Ceil);
    parser->DefineFun("mod", Mod);
    for (const auto& [name, value] : definition_->constants) parser->DefineConst(name, value);
    const bool scalar_gains = gains_.kp.isApprox(gains_.kp(0, 0) * Eigen::MatrixXd::Identity(n_, n_), 0.0) &&
                              gains_.kd.isApprox(gains_.kd(0, 0) * Eigen::MatrixXd::Identity(n_, n_), 0.0);
    if (scalar_gains) {
      parser->DefineConst("kp", gains_.kp(0, 0));
      parser->DefineConst("kd", gains_.kd(0, 0));
    }
    parser->DefineConst("eps", gains_.restitution);
    Variables& x = *vars_;
    parser->DefineVar("t", &x.t);
    for (int i = 0; i < n_; ++i) {
      const std::string k = std::to_string(i + 1);
      const std::size_t s = static_cast<std::size_t>(i);
      parser->DefineVar("q" + k, &x.q[s]);
      parser->DefineVar("v" + k, &x.v[s]);
      parser->DefineVar("r_q" + k, &x.r_q[s]);
      parser->DefineVar("r_v" + k, &x.r_v[s]);
      parser->DefineVar("r_a" + k, &x.r_a[s]);
      parser->DefineVar("h" + k, &x.h[s]);
      for (int j = 0; j < n_; ++j) {
        double* entry = &x.M[static_cast<std::size_t>(i * n_ + j)];
        parser->DefineVar("M" + k + "_" + std::to_string(j + 1), entry);
        if (n_ <= 9) parser->DefineVar("M" + k + std::to_string(j + 1), entry);
      }
    }
    if (n_ == 1) {
      parser->DefineVar("x1", &x.x1);
      parser->DefineVar("x2", &x.x2);
      parser->DefineVar("r1", &x.r1);
      parser->DefineVar("r2", &x.r2);
      parser->DefineVar("f_r", &x.f_r);
      parser->DefineVar("f_x", &x.f_x);
      parser->DefineVar("u_ff", &x.u_ff);
      parser->DefineVar("Va", &x.va);
      parser->DefineVar("Vb", &x.vb);
      parser->DefineVar("Vc", &x.vc);
    }
    parser->SetExpr(expression);
    parser->Eval();  // parses now: errors belong to construction
    for (const auto& [name, storage] : parser->GetUsedVar()) {
      (void)storage;
      const bool reference = name.rfind("r_", 0) == 0 || name == "r1" || name == "r2" || name == "f_r" ||
                             name == "u_ff" || name == "Va" || name == "Vb" || name == "Vc";
      needs_reference_ = needs_reference_ || reference;
      reads_reference_force_ = reads_reference_force_ || name == "f_r" || name == "u_ff";
    }
  } catch (const mu::Parser::exception_type& e) {
    throw std::invalid_argument("law '" + definition_->name + "': " + where + " = '" + expression +
                                "'. Violated constraint: a valid expression (" +
                                DescribeExpressionError(e.GetMsg(), e.GetToken(), e.GetPos(), VariableList(n_)) + ").");
  }
  return parser;
}

void ExpressionLaw::Bind(const LawInput& in, bool control) const {
  Variables& x = *vars_;
  x.t = in.t;
  for (int i = 0; i < n_; ++i) {
    const std::size_t s = static_cast<std::size_t>(i);
    x.q[s] = in.q(i);
    x.v[s] = in.v(i);
    x.r_q[s] = in.r_q(i);
    x.r_v[s] = in.r_v(i);
    x.r_a[s] = in.r_a(i);
    x.h[s] = in.h(i);
    for (int j = 0; j < n_; ++j) x.M[static_cast<std::size_t>(i * n_ + j)] = in.M(i, j);
  }
  if (n_ != 1) return;
  x.x1 = in.q(0);
  x.x2 = in.v(0);
  x.r1 = in.r_q(0);
  x.r2 = in.r_v(0);
  x.f_x = -in.h(0);
  if (control && reads_reference_force_ && in.has_reference) {
    in.model.CalcBiasTerm(in.t, in.r_q, in.r_v, &x.h_r);
    x.f_r = -x.h_r(0);
    x.u_ff = in.r_a(0) - x.f_r;  // (1a) for the reference: r̈ = f(t, r) + u_ff
  }
  if (gains_.P.rows() == 2) {
    const State r(x.r1, x.r2), p(x.x1, x.x2);
    const Eigen::Matrix2d P = gains_.P;
    x.va = LyapunovA(r, p, P);
    x.vb = LyapunovB(r, p, P, gains_.restitution);
    x.vc = LyapunovC(r, p, P, gains_.restitution);
  }
}

void ExpressionLaw::SwitchingFunctions(const LawInput& in, double* s) const {
  Bind(in, false);
  for (std::size_t i = 0; i < switching_.size(); ++i) s[i] = switching_[i]->Eval();
}

int ExpressionLaw::ModeFromSigns(const int* signs) const {
  const std::size_t n = switching_.size();
  for (std::size_t m = 0; m < definition_->modes.size(); ++m) {
    for (const std::string& p : definition_->modes[m].signs) {
      bool match = true;
      for (std::size_t i = 0; i < n && match; ++i) match = p[i] == '*' || (p[i] == '+') == (signs[i] >= 0);
      if (match) return static_cast<int>(m);
    }
  }
  return 0;  // unreachable: IsValid checked that every combination has a mode
}

void ExpressionLaw::Control(const LawInput& in, int mode, Eigen::Ref<Eigen::VectorXd> u) const {
  if (mode < 0 || mode >= static_cast<int>(controls_.size())) {
    throw std::runtime_error("law '" + definition_->name + "': mode " + std::to_string(mode) +
                             " is out of range (it has " + std::to_string(controls_.size()) + ")");
  }
  Bind(in, true);
  const std::vector<std::unique_ptr<mu::Parser>>& control = controls_[static_cast<std::size_t>(mode)];
  for (std::size_t k = 0; k < control.size(); ++k) {
    const double value = control[k]->Eval();
    if (!std::isfinite(value)) {
      std::ostringstream m;
      m.precision(17);
      m << "law '" << definition_->name << "': modes[" << mode << "].control" << (control.size() > 1 ? "[" + std::to_string(k) + "]" : "")
        << " = " << value << " at t = " << in.t << ", q = " << FormatVector(in.q) << ", v = " << FormatVector(in.v)
        << " (not finite)";
      throw std::runtime_error(m.str());
    }
    u(static_cast<Eigen::Index>(k)) = value;
  }
}

double ExpressionLaw::NextBreakpoint(double t) const { return definition_->breakpoints.Next(t); }

}  // namespace hytrack
