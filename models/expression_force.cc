#include "hytrack/models/expression_force.h"
#include "hytrack/models/expression_error.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <muParser.h>

#include "hytrack/models/validation.h"

namespace hytrack {
namespace {

double Floor(double a) { return std::floor(a); }
double Ceil(double a) { return std::ceil(a); }
double Mod(double a, double b) { return a - b * std::floor(a / b); }

// The m-th breakpoint of a schedule with n = times.size() > 0: times[m mod n] + (m div n)·period.
// Next(), CountUpTo() and PieceStart() all use this one formula so that the time the simulator stops at
// (Next) is counted as reached (CountUpTo) bit for bit.
double Nth(const BreakpointSchedule& s, long m) {
  const long n = static_cast<long>(s.times.size());
  if (s.period <= 0.0) return s.times[static_cast<size_t>(m)];
  return s.times[static_cast<size_t>(m % n)] + static_cast<double>(m / n) * s.period;
}

// The first index m with Nth(m) > t (n·∞ when none for a finite schedule).
long FirstAfter(const BreakpointSchedule& s, double t) {
  const long n = static_cast<long>(s.times.size());
  long m = 0;
  if (s.period > 0.0 && t > 0.0) {
    m = std::max(0L, (static_cast<long>(std::floor(t / s.period)) - 1) * n);
  }
  const long limit = s.period > 0.0 ? std::numeric_limits<long>::max() : n;
  while (m < limit && Nth(s, m) <= t) ++m;
  return m;
}

}  // namespace

bool BreakpointSchedule::IsValid(std::string* error) const {
  if (!CheckNonNegative("BreakpointSchedule", "period", period, error)) return false;
  for (size_t i = 0; i < times.size(); ++i) {
    if (!CheckNonNegative("BreakpointSchedule", "times", times[i], error)) return false;
    if (i > 0 && !(times[i] > times[i - 1])) {
      return Violation("BreakpointSchedule", "times", FormatShortest(times[i]),
                       "strictly increasing", error);
    }
    if (period > 0.0 && !(times[i] < period)) {
      return Violation("BreakpointSchedule", "times", FormatShortest(times[i]),
                       "inside [0, period) when period > 0", error);
    }
  }
  return true;
}

double BreakpointSchedule::Next(double t) const {
  if (times.empty()) return std::numeric_limits<double>::infinity();
  const long m = FirstAfter(*this, t);
  if (period <= 0.0 && m >= static_cast<long>(times.size())) {
    return std::numeric_limits<double>::infinity();
  }
  return Nth(*this, m);
}

int BreakpointSchedule::CountUpTo(double t) const {
  if (times.empty()) return 0;
  return static_cast<int>(FirstAfter(*this, t));
}

double BreakpointSchedule::PieceStart(int piece) const {
  if (piece <= 0 || times.empty()) return 0.0;
  const long last = static_cast<long>(times.size()) - 1;
  return Nth(*this, period > 0.0 ? piece - 1L : std::min<long>(piece - 1L, last));
}

ExpressionForce::ExpressionForce(std::string expression, std::map<std::string, double> constants,
                                 BreakpointSchedule breakpoints)
    : expression_(std::move(expression)),
      constants_(std::move(constants)),
      breakpoints_(std::move(breakpoints)),
      parser_(std::make_unique<mu::Parser>()) {
  ThrowIfInvalid(breakpoints_);
  if (expression_.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw std::invalid_argument("ExpressionForce::expression = ''. Violated constraint: not empty.");
  }
  try {
    parser_->DefineFun("floor", Floor);
    parser_->DefineFun("ceil", Ceil);
    parser_->DefineFun("mod", Mod);
    for (const auto& [name, value] : constants_) {
      std::string error;
      if (!CheckFinite("ExpressionForce", ("constants." + name).c_str(), value, &error)) {
        throw std::invalid_argument(error);
      }
      parser_->DefineConst(name, value);
    }
    parser_->DefineVar("t", &t_);
    parser_->DefineVar("x1", &x1_);
    parser_->DefineVar("x2", &x2_);
    parser_->DefineVar("piece", &piece_);
    parser_->DefineVar("tau", &tau_);
    parser_->SetExpr(expression_);
    parser_->Eval();  // parses now, so syntax errors and unknown names surface here
    const mu::varmap_type used = parser_->GetUsedVar();
    depends_on_state_ = used.count("x1") > 0 || used.count("x2") > 0;
    constant_on_pieces_ = !depends_on_state_ && used.count("t") == 0 && used.count("tau") == 0;
  } catch (const mu::Parser::exception_type& e) {
    std::ostringstream m;
    m << "expression '" << expression_ << "' is invalid: "
      << DescribeExpressionError(e.GetMsg(), e.GetToken(), e.GetPos(), "t, x1, x2, piece, tau");
    throw std::invalid_argument(m.str());
  }
}

ExpressionForce::~ExpressionForce() = default;

double ExpressionForce::Value(double t, double x1, double x2, int piece) const {
  t_ = t;
  x1_ = x1;
  x2_ = x2;
  piece_ = piece;
  // tau is measured from the piece's own starting breakpoint, also when t lies a little past
  // the piece's end (CVODE evaluates slightly beyond a segment).
  tau_ = t - breakpoints_.PieceStart(piece);
  try {
    return parser_->Eval();
  } catch (const mu::Parser::exception_type& e) {
    throw std::runtime_error("expression '" + expression_ + "' failed: " + e.GetMsg());
  }
}

int ExpressionForce::Piece(double t_begin, double /*t_end*/) const {
  return breakpoints_.CountUpTo(t_begin);
}

double ExpressionForce::NextBreakpoint(double t) const { return breakpoints_.Next(t); }

std::string ExpressionForce::Describe() const {
  std::ostringstream d;
  d << "expression '" << expression_ << "'";
  if (!breakpoints_.times.empty()) {
    d << " with " << breakpoints_.times.size() << " breakpoint(s)";
    if (breakpoints_.period > 0.0) d << " every " << breakpoints_.period << " s";
  }
  return d.str();
}

}  // namespace hytrack
