#include "hytrack/controllers/expression_law.h"
#include "hytrack/models/expression_error.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <muParser.h>

#include "hytrack/controllers/lyapunov.h"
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
    if (modes[m].control.empty()) return fail("modes[" + std::to_string(m) + "].control", "''", "an expression");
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
  return true;
}

namespace {

double Floor(double a) { return std::floor(a); }
double Ceil(double a) { return std::ceil(a); }
double Mod(double a, double b) { return a - b * std::floor(a / b); }

}  // namespace

ExpressionLaw::ExpressionLaw(std::shared_ptr<const ExpressionLawDefinition> definition,
                             const ControllerGains& gains)
    : definition_(std::move(definition)), gains_(gains) {
  ThrowIfInvalid(gains_);
  std::string error;
  if (!definition_->IsValid(&error)) throw std::invalid_argument(error);
  kp_ = gains_.kp;
  kd_ = gains_.kd;
  eps_ = gains_.restitution;
  for (std::size_t i = 0; i < definition_->switching.size(); ++i) {
    switching_.push_back(MakeParser(definition_->switching[i], "switching[" + std::to_string(i) + "]"));
  }
  for (std::size_t m = 0; m < definition_->modes.size(); ++m) {
    controls_.push_back(MakeParser(definition_->modes[m].control, "modes[" + std::to_string(m) + "].control"));
  }
}

ExpressionLaw::~ExpressionLaw() = default;

std::unique_ptr<mu::Parser> ExpressionLaw::MakeParser(const std::string& expression,
                                                      const std::string& where) const {
  auto parser = std::make_unique<mu::Parser>();
  try {
    parser->DefineFun("floor", Floor);
    parser->DefineFun("ceil", Ceil);
    parser->DefineFun("mod", Mod);
    for (const auto& [name, value] : definition_->constants) parser->DefineConst(name, value);
    parser->DefineConst("kp", kp_);
    parser->DefineConst("kd", kd_);
    parser->DefineConst("eps", eps_);
    auto var = [&](const char* name, double* storage) { parser->DefineVar(name, storage); };
    var("t", &t_);
    var("r1", &r1_);
    var("r2", &r2_);
    var("x1", &x1_);
    var("x2", &x2_);
    var("f_r", &f_r_);
    var("f_x", &f_x_);
    var("u_ff", &u_ff_);
    var("Va", &va_);
    var("Vb", &vb_);
    var("Vc", &vc_);
    parser->SetExpr(expression);
    parser->Eval();  // parses now: errors belong to construction
  } catch (const mu::Parser::exception_type& e) {
    throw std::invalid_argument("law '" + definition_->name + "': " + where + " = '" + expression +
                                "'. Violated constraint: a valid expression (" +
                                DescribeExpressionError(e.GetMsg(), e.GetToken(), e.GetPos(),
                                                        "t, r1, r2, x1, x2, f_r, f_x, u_ff, Va, Vb, Vc, kp, kd, eps") +
                                ").");
  }
  return parser;
}

void ExpressionLaw::Bind(double t, const State& r, const State& x, const ModelTerms* terms) const {
  t_ = t;
  r1_ = r(0);
  r2_ = r(1);
  x1_ = x(0);
  x2_ = x(1);
  va_ = LyapunovA(r, x, gains_.P);
  vb_ = LyapunovB(r, x, gains_.P, gains_.restitution);
  vc_ = LyapunovC(r, x, gains_.P, gains_.restitution);
  if (terms != nullptr) {
    f_r_ = terms->f_r;
    f_x_ = terms->f_x;
    u_ff_ = terms->u_ff;
  }
}

void ExpressionLaw::SwitchingFunctions(double t, const State& r, const State& x, double* s) const {
  Bind(t, r, x, nullptr);
  for (std::size_t i = 0; i < switching_.size(); ++i) s[i] = switching_[i]->Eval();
}

int ExpressionLaw::ModeFromSigns(const int* signs) const {
  const std::size_t n = switching_.size();
  for (std::size_t m = 0; m < definition_->modes.size(); ++m) {
    for (const std::string& p : definition_->modes[m].signs) {
      bool match = true;
      for (std::size_t i = 0; i < n && match; ++i) {
        match = p[i] == '*' || (p[i] == '+') == (signs[i] >= 0);
      }
      if (match) return static_cast<int>(m);
    }
  }
  return 0;  // unreachable: IsValid checked that every combination has a mode
}

double ExpressionLaw::Control(double t, const State& r, const State& x, const ModelTerms& terms,
                              int mode) const {
  if (mode < 0 || mode >= static_cast<int>(controls_.size())) {
    throw std::runtime_error("law '" + definition_->name + "': mode " + std::to_string(mode) +
                             " is out of range (it has " + std::to_string(controls_.size()) + ")");
  }
  Bind(t, r, x, &terms);
  const double u = controls_[mode]->Eval();
  if (!std::isfinite(u)) {
    std::ostringstream m;
    m.precision(17);
    m << "law '" << definition_->name << "': modes[" << mode << "].control = " << u
      << " at t = " << t << ", r = (" << r(0) << ", " << r(1) << "), x = (" << x(0) << ", " << x(1)
      << ") (not finite)";
    throw std::runtime_error(m.str());
  }
  return u;
}

}  // namespace hytrack
