// Expressions of time t from model files ("5*sin(2*pi*t)", "0.5*t^2", "step(t, 1, 0, 2, 0.3)"),
// with f(t), f'(t) and f''(t) exact to round-off: the derivatives are symbolic (GiNaC), never
// finite differences. For prescribed motion (Phi = q - f(t), Phi_t = -f', gamma has f'') and
// time-varying forces.
//
// Syntax (case-sensitive; spaces, tabs and line breaks between tokens are ignored):
//   numbers     2   0.5   .5   5.   1e-3   2.5E+4      (read as the nearest double, as in C)
//   names       t (time), pi
//   operators   + - * / ^ and unary - +, parentheses. Precedence, lowest first: + -, then * /
//               (left-associative), then unary - +, then ^ (right-associative, its exponent may
//               carry a sign): -t^2 = -(t^2), 2^3^2 = 2^9, 2^-t*3 = (2^(-t))*3, 2*-t+3 = 3-2t.
//   functions   sin cos tan asin acos atan sinh cosh tanh exp log (natural) sqrt abs  (1 argument)
//               atan2(y, x)
//               step(x, x0, h0, x1, h1)   ADAMS' cubic step: h0 for x <= x0, h1 for x >= x1,
//                   h0 + (h1-h0) s^2 (3-2s) with s = (x-x0)/(x1-x0) between. Every argument may
//                   be an expression (of t); x0 < x1 is required (checked when both are
//                   constants, else step is NaN where x0 >= x1). Its f'' jumps at x0 and x1;
//                   there the value of the flat side is given (0 for h0, h1 constant).
// Anything else (another name such as x or e, another function, **, implicit products such as
// 2t, an empty text) is an ExpressionError.
//
// Semantics: numbers keep their exact (double) value through GiNaC's exact arithmetic, and the
// expression is simplified symbolically, so 0.5*t^2 has f'' = 1 exactly, t/t is 1 also at t = 0
// and sqrt(t)^2 is t also for t < 0; d abs(x)/dt = sgn(x) x' (0 at x = 0). The parts without t
// are evaluated once, by GiNaC to 17 digits; one that is not real (sqrt(-4), asin(2)) is an
// error, as are 1/0, log(0), tan(pi/2). Where a value is not finite or not real for some t
// (log(t) at t <= 0) eval() returns it as it is (inf or NaN): the caller checks.
//
// Threads: parse() (GiNaC) is serialised by a mutex inside; eval() of distinct objects
// (a copy included) may run on several threads at once, one object on one thread at a time.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

namespace skymbd {

/// A bad expression: what() is one line; column() is the 1-based column inside the expression
/// text of the problem (1 when unknown).
class ExpressionError : public std::runtime_error {
 public:
  ExpressionError(const std::string& msg, int column);
  int column() const { return column_; }

 private:
  int column_;
};

/// f(t) from a text, with f' and f'' exact. Copyable (a copy is independent: it may be evaluated
/// on another thread at the same time as the original), movable.
class TimeFunction {
 public:
  TimeFunction();                          // f = 0
  explicit TimeFunction(double constant);  // f = constant
  /// Parses, differentiates twice and compiles; throws ExpressionError. A derivative too long
  /// for the evaluator (muparser's 20000 characters) is not compiled: eval() gives NaN for it
  /// and derivativesError() says why; f itself must fit.
  static TimeFunction parse(const std::string& text);

  TimeFunction(const TimeFunction& other);
  TimeFunction(TimeFunction&& other) noexcept;
  TimeFunction& operator=(const TimeFunction& other);
  TimeFunction& operator=(TimeFunction&& other) noexcept;
  ~TimeFunction();

  /// true for a number or an expression without t (after simplification: "t - t" is constant)
  bool isConstant() const { return !compiled_; }
  /// the text given (or the number, formatted so that it reads back the same: std::to_chars)
  const std::string& text() const { return text_; }
  /// f, f', f'' in the form they are evaluated (muparser syntax; "" for a constant); for
  /// diagnostics
  std::string compiledText(int derivative) const;
  /// Empty when f' and f'' can be evaluated; else why not (for those that need them: drivers).
  std::string derivativesError() const;

  /// f(t) alone (the derivatives are not evaluated). Allocates nothing.
  double value(double t) const { return compiled_ ? valueCompiled(t) : constant_; }
  /// f, f', f'' at t. Allocates nothing (after construction); const, but one object is not to be
  /// evaluated by two threads at once (it writes t into its compiled form).
  void eval(double t, double& f, double& fd, double& fdd) const {
    if (!compiled_) {
      f = constant_;
      fd = 0.0;
      fdd = 0.0;
      return;
    }
    evalCompiled(t, f, fd, fdd);
  }

 private:
  struct Compiled;  // the muparser programs (expression.cpp)
  void evalCompiled(double t, double& f, double& fd, double& fdd) const;
  double valueCompiled(double t) const;

  std::string text_;
  double constant_ = 0.0;               // f when constant
  std::unique_ptr<Compiled> compiled_;  // null when constant
};

}  // namespace skymbd
