// Expressions of t: our parser builds a GiNaC expression, GiNaC differentiates it twice, our
// printer writes f, f', f'' in muparser's syntax and muparser compiles them to bytecode bound to
// one double t.
//
// Why not GiNaC's own parser (GiNaC::parser, 1.8.6), as first planned: it gets precedence wrong
// and cannot say where a problem is. Measured with a strict parser and a symtab {t, pi}:
//   "2*-t+3"  -> 6-2*t      (its unary minus swallows the rest of the sum: 2*(-t+3))
//   "t^-2*3"  -> t^(-6)     (likewise: t^(-(2*3)))
//   "2^3^2"   -> std::invalid_argument "power should have exactly 2 operands"
//   "t#c"     -> t          ('#' starts a comment)
//   "I*t", "Pi", "Euler"    accepted as GiNaC's literals whatever the symtab
//   "1e"      -> a CLN exception quoting an uninitialised byte
// and every parse_error has line 0, column 0 and a two-line what(). So the text is read by a
// small recursive-descent parser here (exact columns, C-like precedence); the symbolic work,
// differentiation above all, stays GiNaC's.
//
// Nor GiNaC's print_csrc_double as the printer: it prints Pi as "Pi", complex numbers as
// "std::complex<double>(...)", floats with %.16e; ours writes doubles with std::to_chars (they
// read back the same), parenthesises every compound, and maps our own functions.
#include "elements/expression.hpp"

#include "model/text.hpp"

#include <ginac/ginac.h>
#include <muParser.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

namespace skymbd {

ExpressionError::ExpressionError(const std::string& msg, int column)
    : std::runtime_error(printable(msg, std::string::npos, true)), column_(column < 1 ? 1 : column) {}

namespace {

std::string formatDouble(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

// ---------------------------------------------------------------------------------------------
// GiNaC functions of our own.
//  skabs(x):            |x|, with d|x| = sksgn(x) dx (GiNaC's abs differentiates to
//                        x/abs(x), NaN at x = 0, and its second derivative is a cancellation)
//  sksgn(x):            -1, 0, 1; derivative 0
//  skstep(n, x, x0, x1): D^n S(s), s = (x-x0)/(x1-x0), n = 0..3, where S(s) = 0 for s <= 0,
//                        1 for s >= 1, s^2 (3-2s) between; the derivatives are those of the
//                        cubic inside and 0 outside (at s = 0 and s = 1 included).
//                        step(x, x0, h0, x1, h1) = h0 + (h1-h0) skstep(0, x, x0, x1).
// Their names are not those of GiNaC's functions (a second "abs" makes GiNaC warn on stderr).
DECLARE_FUNCTION_1P(skabs)
DECLARE_FUNCTION_1P(sksgn)
DECLARE_FUNCTION_4P(skstep)

bool realNumeric(const GiNaC::ex& x) {
  return GiNaC::is_exactly_a<GiNaC::numeric>(x) && GiNaC::ex_to<GiNaC::numeric>(x).is_real();
}

GiNaC::ex skabsEval(const GiNaC::ex& x) {
  if (realNumeric(x)) return GiNaC::abs(GiNaC::ex_to<GiNaC::numeric>(x));
  return skabs(x).hold();
}
GiNaC::ex skabsEvalf(const GiNaC::ex& x) { return skabsEval(x.evalf()); }
GiNaC::ex skabsDeriv(const GiNaC::ex& x, unsigned) { return sksgn(x); }

GiNaC::ex sksgnEval(const GiNaC::ex& x) {
  if (realNumeric(x)) return GiNaC::numeric(GiNaC::ex_to<GiNaC::numeric>(x).csgn());
  return sksgn(x).hold();
}
GiNaC::ex sksgnEvalf(const GiNaC::ex& x) { return sksgnEval(x.evalf()); }
GiNaC::ex sksgnDeriv(const GiNaC::ex&, unsigned) { return 0; }

// D^n S(s) for real numeric arguments (exact for rationals); unevaluated otherwise or when
// x0 >= x1
GiNaC::ex skstepEval(const GiNaC::ex& n, const GiNaC::ex& x, const GiNaC::ex& x0, const GiNaC::ex& x1) {
  if (!realNumeric(n) || !realNumeric(x) || !realNumeric(x0) || !realNumeric(x1))
    return skstep(n, x, x0, x1).hold();
  using GiNaC::numeric;
  const numeric& a = GiNaC::ex_to<numeric>(x0);
  const numeric& b = GiNaC::ex_to<numeric>(x1);
  if (!(a < b)) return skstep(n, x, x0, x1).hold();
  const numeric s = (GiNaC::ex_to<numeric>(x) - a) / (b - a);
  const int k = GiNaC::ex_to<numeric>(n).to_int();
  const bool inside = s > 0 && s < 1;
  switch (k) {
    case 0:
      return s <= 0 ? numeric(0) : s >= 1 ? numeric(1) : s * s * (3 - 2 * s);
    case 1:
      return inside ? 6 * s * (1 - s) : numeric(0);
    case 2:
      return inside ? 6 - 12 * s : numeric(0);
    case 3:
      return inside ? numeric(-12) : numeric(0);
    default:
      return 0;
  }
}
GiNaC::ex skstepEvalf(const GiNaC::ex& n, const GiNaC::ex& x, const GiNaC::ex& x0, const GiNaC::ex& x1) {
  return skstepEval(n, x.evalf(), x0.evalf(), x1.evalf());
}
// d/dx D^n S = D^(n+1) S / (x1-x0), d/dx0 = D^(n+1) S (x-x1)/(x1-x0)^2, d/dx1 = D^(n+1) S (x0-x)/(x1-x0)^2
GiNaC::ex skstepDeriv(const GiNaC::ex& n, const GiNaC::ex& x, const GiNaC::ex& x0, const GiNaC::ex& x1,
                      unsigned param) {
  if (param == 0) throw std::logic_error("skstep: the order is not a variable");
  const int k = GiNaC::ex_to<GiNaC::numeric>(n).to_int();
  if (k >= 3) return 0;  // D^3 S is piecewise constant
  const GiNaC::ex next = skstep(k + 1, x, x0, x1);
  const GiNaC::ex len = x1 - x0;
  if (param == 1) return next / len;
  if (param == 2) return next * (x - x1) / GiNaC::pow(len, 2);
  return next * (x0 - x) / GiNaC::pow(len, 2);
}

// NAME_SERIAL::serial (declared by DECLARE_FUNCTION_nP above) is given on first use, under the
// mutex below, rather than by REGISTER_FUNCTION at static initialisation: a parse() from another
// file's static initialiser then finds the functions registered
unsigned skabs_SERIAL::serial = 0;
unsigned sksgn_SERIAL::serial = 0;
unsigned skstep_SERIAL::serial = 0;
void registerFunctions() {
  using GiNaC::function;
  using GiNaC::function_options;
  static const bool done = [] {
    skabs_SERIAL::serial = function::register_new(
        function_options("skabs", skabs_NPARAMS).eval_func(skabsEval).evalf_func(skabsEvalf).derivative_func(skabsDeriv));
    sksgn_SERIAL::serial = function::register_new(
        function_options("sksgn", sksgn_NPARAMS).eval_func(sksgnEval).evalf_func(sksgnEvalf).derivative_func(sksgnDeriv));
    skstep_SERIAL::serial = function::register_new(function_options("skstep", skstep_NPARAMS)
                                                       .eval_func(skstepEval)
                                                       .evalf_func(skstepEvalf)
                                                       .derivative_func(skstepDeriv));
    return true;
  }();
  (void)done;
}

// GiNaC is not thread-safe (non-atomic reference counts, shared flyweights): every use of it,
// construction and destruction of its objects included, is under this mutex
std::mutex& ginacMutex() {
  static std::mutex m;
  return m;
}

// ---------------------------------------------------------------------------------------------
// The text -> GiNaC expression.

constexpr int kMaxDepth = 200;  // nesting of parentheses, signs and exponents (the parser recurses)

struct Fail {
  enum Kind { syntax, message } kind;
  std::string what;  // syntax: the reason, after "does not parse: "; message: complete
  int column;
};

struct Token {
  enum Kind { end, number, name, op } kind = end;
  std::size_t pos = 0;  // 0-based
  std::size_t len = 0;
  double value = 0.0;   // number
  char c = 0;           // op: + - * / ^ ( ) ,
};

std::string quoted(const std::string& text) {
  // appended, not "'" + ...: GCC 12 warns of an overlapping memcpy in that form where it is
  // inlined (-Wrestrict, a false positive: GCC bug 105329)
  std::string s(1, '\'');
  s += printable(text, 120, true);
  s += '\'';
  return s;
}

class Reader {
 public:
  Reader(const std::string& text, const GiNaC::symbol& t) : s_(text), t_(t) { next(); }

  GiNaC::ex read() {
    GiNaC::ex e = expression();
    if (tok_.kind != Token::end) unexpected();
    return e;
  }

 private:
  const std::string& s_;
  const GiNaC::symbol& t_;
  Token tok_, prev_;
  std::vector<std::size_t> open_;  // 0-based positions of the '(' not yet closed
  int depth_ = 0;

  int col(std::size_t pos) const { return static_cast<int>(pos) + 1; }
  std::string tokText(const Token& k) const { return printable(s_.substr(k.pos, k.len), 40, true); }
  [[noreturn]] void syntax(const std::string& why, std::size_t pos) const {
    throw Fail{Fail::syntax, why + " at column " + std::to_string(col(pos)), col(pos)};
  }
  [[noreturn]] void notClosed() const {
    const std::size_t pos = open_.back();
    throw Fail{Fail::syntax, "'(' at column " + std::to_string(col(pos)) + " is not closed", col(pos)};
  }
  // at the end where an operand should be
  [[noreturn]] void endTooSoon() const {
    if (!open_.empty()) notClosed();
    syntax("nothing after '" + tokText(prev_) + "'", prev_.pos);
  }
  [[noreturn]] void message(const std::string& msg, std::size_t pos) const {
    throw Fail{Fail::message, msg + " in expression " + quoted(s_), col(pos)};
  }

  static bool space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }
  static bool digit(char c) { return c >= '0' && c <= '9'; }
  static bool alpha(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }

  void next() {
    std::size_t i = tok_.pos + tok_.len;
    while (i < s_.size() && space(s_[i])) ++i;
    prev_ = tok_;
    tok_ = Token{};
    tok_.pos = i;
    if (i == s_.size()) return;
    const char c = s_[i];
    if (digit(c) || (c == '.' && i + 1 < s_.size() && digit(s_[i + 1]))) {
      std::size_t j = i;
      while (j < s_.size() && digit(s_[j])) ++j;
      if (j < s_.size() && s_[j] == '.') {
        ++j;
        while (j < s_.size() && digit(s_[j])) ++j;
      }
      if (j < s_.size() && (s_[j] == 'e' || s_[j] == 'E')) {
        std::size_t k = j + 1;
        if (k < s_.size() && (s_[k] == '+' || s_[k] == '-')) ++k;
        if (k >= s_.size() || !digit(s_[k])) {
          // "1e", "2e-": a number's exponent without digits (1e3 is a number, e alone a name)
          while (k < s_.size() && (alpha(s_[k]) || digit(s_[k]))) ++k;
          syntax("bad number '" + printable(s_.substr(i, k - i), 40, true) + "'", i);
        }
        while (k < s_.size() && digit(s_[k])) ++k;
        j = k;
      }
      tok_.kind = Token::number;
      tok_.len = j - i;
      const auto r = std::from_chars(s_.data() + i, s_.data() + j, tok_.value);
      if (r.ec != std::errc() || r.ptr != s_.data() + j || !std::isfinite(tok_.value))
        syntax("number '" + s_.substr(i, j - i) + "' is out of range", i);
      return;
    }
    if (alpha(c)) {
      std::size_t j = i;
      while (j < s_.size() && (alpha(s_[j]) || digit(s_[j]))) ++j;
      tok_.kind = Token::name;
      tok_.len = j - i;
      return;
    }
    switch (c) {
      case '+': case '-': case '*': case '/': case '^': case '(': case ')': case ',':
        tok_.kind = Token::op;
        tok_.len = 1;
        tok_.c = c;
        return;
      default:
        break;
    }
    // one character, a whole UTF-8 sequence when there is one (printable() keeps it)
    std::size_t n = 1;
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0xc2 && u <= 0xf4) {
      n = u >= 0xf0 ? 4 : u >= 0xe0 ? 3 : 2;
      if (i + n > s_.size()) n = 1;
      for (std::size_t k = 1; k < n; ++k)
        if ((static_cast<unsigned char>(s_[i + k]) & 0xc0) != 0x80) n = 1;
    }
    syntax("unexpected character '" + printable(s_.substr(i, n)) + "'", i);
  }

  bool isOp(char c) const { return tok_.kind == Token::op && tok_.c == c; }

  // the token after a complete operand is not an operator that may follow it
  [[noreturn]] void unexpected() const {
    if (tok_.kind == Token::end) endTooSoon();  // inside parentheses (read() stops at the end)
    if (isOp(')')) syntax(open_.empty() ? "')' without '('" : "unexpected ')'", tok_.pos);
    if (isOp(',')) syntax("',' outside a function's arguments", tok_.pos);
    syntax("missing operator before '" + tokText(tok_) + "'", tok_.pos);
  }

  struct Depth {
    Reader& r;
    explicit Depth(Reader& reader) : r(reader) {
      if (++r.depth_ > kMaxDepth) r.syntax("nesting deeper than " + std::to_string(kMaxDepth), r.tok_.pos);
    }
    ~Depth() { --r.depth_; }
  };

  // GiNaC may throw while it simplifies (1/0, log(0), tan(pi/2)): tell where
  template <class F>
  GiNaC::ex guarded(F&& f, std::size_t pos) const {
    try {
      return f();
    } catch (const Fail&) {
      throw;
    } catch (const std::exception& e) {
      std::string why = e.what();
      why = why.substr(0, why.find('\n'));
      throw Fail{Fail::message,
                 "expression " + quoted(s_) + " cannot be evaluated at column " + std::to_string(col(pos)) + ": " + why,
                 col(pos)};
    }
  }

  // expression := term (('+' | '-') term)*
  GiNaC::ex expression() {
    GiNaC::ex e = term();
    while (isOp('+') || isOp('-')) {
      const bool minus = tok_.c == '-';
      const std::size_t pos = tok_.pos;
      next();
      GiNaC::ex r = term();
      e = guarded([&] { return minus ? e - r : e + r; }, pos);
    }
    return e;
  }

  // term := unary (('*' | '/') unary)*
  GiNaC::ex term() {
    GiNaC::ex e = unary();
    while (isOp('*') || isOp('/')) {
      const bool divide = tok_.c == '/';
      const std::size_t pos = tok_.pos;
      next();
      GiNaC::ex r = unary();
      if (divide && r.is_zero()) message("division by zero at column " + std::to_string(col(pos)), pos);
      e = guarded([&] { return divide ? e / r : e * r; }, pos);
    }
    return e;
  }

  // unary := ('-' | '+') unary | power
  GiNaC::ex unary() {
    if (isOp('-')) {
      Depth d(*this);
      next();
      return -unary();
    }
    if (isOp('+')) {
      Depth d(*this);
      next();
      return unary();
    }
    return power();
  }

  // power := primary ('^' unary)?     (right-associative: the exponent is a unary)
  GiNaC::ex power() {
    GiNaC::ex base = primary();
    if (!isOp('^')) return base;
    const std::size_t pos = tok_.pos;
    Depth d(*this);
    next();
    GiNaC::ex exponent = unary();
    return guarded([&] { return makePower(base, exponent, pos); }, pos);
  }

  // numeric^integer exactly unless it is huge ((2^1000)^1000 has a million bits; 2^2^2^2^9 would
  // not fit in memory): then as a double
  GiNaC::ex makePower(const GiNaC::ex& base, const GiNaC::ex& exponent, std::size_t pos) const {
    using GiNaC::numeric;
    if (GiNaC::is_exactly_a<numeric>(base) && GiNaC::is_exactly_a<numeric>(exponent)) {
      const numeric& b = GiNaC::ex_to<numeric>(base);
      const numeric& x = GiNaC::ex_to<numeric>(exponent);
      if (b.is_zero() && x.is_real() && x.is_negative())
        message("division by zero at column " + std::to_string(col(pos)), pos);
      // (said here: GiNaC throws for 0^0 and leaks the product it was building)
      if (b.is_zero() && x.is_zero()) message("0^0 is not defined, at column " + std::to_string(col(pos)), pos);
      if (b.is_rational() && x.is_integer()) {
        const double bits = std::max(1.0, static_cast<double>(b.numer().int_length() + b.denom().int_length()));
        if (bits * std::fabs(x.to_double()) > 4e6) {
          const double v = std::pow(b.to_double(), x.to_double());
          if (!std::isfinite(v)) message("number out of range at column " + std::to_string(col(pos)), pos);
          return exactNumber(v);
        }
      }
    }
    return GiNaC::pow(base, exponent);
  }

  // primary := number | 't' | 'pi' | function '(' expression (',' expression)* ')' | '(' expression ')'
  GiNaC::ex primary() {
    if (tok_.kind == Token::number) {
      const double v = tok_.value;
      next();
      return exactNumber(v);
    }
    if (tok_.kind == Token::name) {
      const Token name = tok_;
      const std::string id = s_.substr(name.pos, name.len);
      next();
      const bool call = isOp('(');
      if (id == "t" || id == "pi") {
        if (call) message("'" + id + "' is not a function", name.pos);
        return id == "t" ? GiNaC::ex(t_) : GiNaC::ex(GiNaC::Pi);
      }
      const Function* f = findFunction(id);
      if (!f) message(std::string(call ? "unknown function '" : "unknown variable '") + printable(id, 40) + "'", name.pos);
      if (!call) message("function '" + id + "' without its arguments in parentheses", name.pos);
      Depth d(*this);
      open_.push_back(tok_.pos);
      next();
      std::vector<GiNaC::ex> args;
      while (true) {
        args.push_back(expression());
        if (isOp(',')) {
          next();
          continue;
        }
        if (isOp(')')) break;
        unexpected();
      }
      open_.pop_back();
      next();
      if (static_cast<int>(args.size()) != f->nargs)
        message("function '" + id + "' takes " + std::to_string(f->nargs) +
                    (f->nargs == 1 ? " argument, not " : " arguments, not ") + std::to_string(args.size()) + ",",
                name.pos);
      if (id == "step") checkStep(args, name.pos);
      return guarded([&] { return f->make(args); }, name.pos);
    }
    if (isOp('(')) {
      Depth d(*this);
      open_.push_back(tok_.pos);
      next();
      GiNaC::ex e = expression();
      if (!isOp(')')) unexpected();
      open_.pop_back();
      next();
      return e;
    }
    if (tok_.kind == Token::end) endTooSoon();
    syntax("unexpected '" + tokText(tok_) + "'", tok_.pos);
  }

  void checkStep(const std::vector<GiNaC::ex>& a, std::size_t pos) const {
    if (a[1].has(t_) || a[3].has(t_)) return;  // checked at each t: NaN where x0 >= x1
    const GiNaC::ex x0 = a[1].evalf(), x1 = a[3].evalf();
    if (!realNumeric(x0) || !realNumeric(x1)) return;  // not real: reported later
    if (!(GiNaC::ex_to<GiNaC::numeric>(x0) < GiNaC::ex_to<GiNaC::numeric>(x1)))
      message("step(x, x0, h0, x1, h1) needs x0 < x1, here x0 = " +
                  formatDouble(GiNaC::ex_to<GiNaC::numeric>(x0).to_double()) +
                  " and x1 = " + formatDouble(GiNaC::ex_to<GiNaC::numeric>(x1).to_double()) + ",",
              pos);
  }

 public:
  // the double v as the exact rational it is (numbers keep their value through GiNaC's exact
  // arithmetic: 0.5*t^2 has f'' = 1 exactly)
  static GiNaC::numeric exactNumber(double v) {
    using GiNaC::numeric;
    if (v == 0.0) return numeric(0);
    int e = 0;
    const double m = std::frexp(v, &e);  // v = m 2^e, 0.5 <= |m| < 1
    const long mant = static_cast<long>(std::ldexp(m, 53));
    e -= 53;
    const numeric two(2);
    return e >= 0 ? numeric(mant) * two.power(e) : numeric(mant) / two.power(-e);
  }

  struct Function {
    const char* name;
    int nargs;
    GiNaC::ex (*make)(const std::vector<GiNaC::ex>&);
  };
  static const Function* findFunction(const std::string& id) {
    using A = const std::vector<GiNaC::ex>&;
    static const Function table[] = {
        {"sin", 1, [](A a) -> GiNaC::ex { return GiNaC::sin(a[0]); }},
        {"cos", 1, [](A a) -> GiNaC::ex { return GiNaC::cos(a[0]); }},
        {"tan", 1, [](A a) -> GiNaC::ex { return GiNaC::tan(a[0]); }},
        {"asin", 1, [](A a) -> GiNaC::ex { return GiNaC::asin(a[0]); }},
        {"acos", 1, [](A a) -> GiNaC::ex { return GiNaC::acos(a[0]); }},
        {"atan", 1, [](A a) -> GiNaC::ex { return GiNaC::atan(a[0]); }},
        {"atan2", 2, [](A a) -> GiNaC::ex { return GiNaC::atan2(a[0], a[1]); }},
        {"sinh", 1, [](A a) -> GiNaC::ex { return GiNaC::sinh(a[0]); }},
        {"cosh", 1, [](A a) -> GiNaC::ex { return GiNaC::cosh(a[0]); }},
        {"tanh", 1, [](A a) -> GiNaC::ex { return GiNaC::tanh(a[0]); }},
        {"exp", 1, [](A a) -> GiNaC::ex { return GiNaC::exp(a[0]); }},
        {"log", 1, [](A a) -> GiNaC::ex { return GiNaC::log(a[0]); }},
        {"sqrt", 1, [](A a) -> GiNaC::ex { return GiNaC::sqrt(a[0]); }},
        {"abs", 1, [](A a) -> GiNaC::ex { return GiNaC::ex(skabs(a[0])); }},
        {"step", 5,
         [](A a) -> GiNaC::ex { return a[2] + (a[4] - a[2]) * skstep(GiNaC::numeric(0), a[0], a[1], a[3]); }},
    };
    for (const Function& f : table)
      if (id == f.name) return &f;
    return nullptr;
  }
};

// ---------------------------------------------------------------------------------------------
// GiNaC expression -> muparser text. Every compound is parenthesised, so muparser's precedence
// (of unary minus against ^ in particular) never matters. The parts without t (pi^2*20, log(2),
// sin(1)) are evaluated here by GiNaC to 17 digits and written as one double each; a part that
// is not real there (asin(2), log(-2)) is an error.

struct NotReal {
  std::string what;  // the part, as GiNaC prints it
};
struct Unprintable {
  std::string what;
};

class Printer {
 public:
  explicit Printer(const GiNaC::symbol& t) : t_(t) {}

  std::string print(const GiNaC::ex& e) const {
    using namespace GiNaC;
    if (!e.has(t_)) return number(constantValue(e));
    if (is_a<symbol>(e)) return "t";  // the only symbol
    if (is_exactly_a<add>(e)) {
      std::string s = "(";
      ex c = 0;  // the terms without t, summed
      for (std::size_t i = 0; i < e.nops(); ++i) {
        if (!e.op(i).has(t_)) {
          c += e.op(i);
          continue;
        }
        if (s.size() > 1) s += '+';
        s += print(e.op(i));
      }
      if (!c.is_zero()) s += "+" + number(constantValue(c));
      return s + ")";
    }
    if (is_exactly_a<mul>(e)) return product(e);
    if (is_exactly_a<power>(e)) {
      const ex& x = e.op(1);
      if (negativeNumber(x)) return "(1/" + powerText(e.op(0), -ex_to<numeric>(x)) + ")";
      return powerText(e.op(0), x);
    }
    if (is_a<function>(e)) return call(ex_to<function>(e));
    throw Unprintable{text(e)};
  }

  // e without t as a real number (GiNaC's evalf, Digits = 17)
  static GiNaC::numeric constantValue(const GiNaC::ex& e) {
    const GiNaC::ex v = GiNaC::is_exactly_a<GiNaC::numeric>(e) ? e : e.evalf();
    if (!GiNaC::is_exactly_a<GiNaC::numeric>(v)) throw Unprintable{text(e)};
    if (!GiNaC::ex_to<GiNaC::numeric>(v).is_real()) throw NotReal{text(e)};
    return GiNaC::ex_to<GiNaC::numeric>(v);
  }

  static std::string text(const GiNaC::ex& e) {
    std::ostringstream os;
    os << e;
    return printable(os.str(), 120, true);
  }

 private:
  const GiNaC::symbol& t_;

  static bool negativeNumber(const GiNaC::ex& x) {
    return GiNaC::is_exactly_a<GiNaC::numeric>(x) && GiNaC::ex_to<GiNaC::numeric>(x).is_real() &&
           GiNaC::ex_to<GiNaC::numeric>(x).is_negative();
  }

  static std::string number(const GiNaC::numeric& n) {
    const double v = n.to_double();  // rounded to nearest (CLN)
    if (std::isinf(v)) return v > 0 ? "inf" : "(-inf)";
    const std::string s = formatDouble(v);
    return v < 0 ? "(" + s + ")" : s;
  }

  // an integer that a double holds exactly (and prints as such)
  static bool smallInteger(const GiNaC::numeric& n) { return n.is_integer() && n.numer().int_length() <= 53; }

  // b^x with x a positive number or any expression, as one atom
  std::string powerText(const GiNaC::ex& b, const GiNaC::ex& x) const {
    using namespace GiNaC;
    if (x.is_equal(numeric(1, 2))) return "sqrt(" + print(b) + ")";
    if (x.is_equal(numeric(1))) return print(b);
    return "(" + print(b) + "^" + print(x) + ")";
  }

  // the factors without t as one coefficient first (a rational p/q with small p and q as
  // p*.../q: t/3, not 0.333...*t); factors with a negative numeric exponent below the line
  std::string product(const GiNaC::ex& e) const {
    using namespace GiNaC;
    std::vector<std::string> up, down;
    ex c = 1;
    for (std::size_t i = 0; i < e.nops(); ++i) {
      const ex& f = e.op(i);
      if (!f.has(t_))
        c *= f;
      else if (is_exactly_a<power>(f) && negativeNumber(f.op(1)))
        down.push_back(powerText(f.op(0), -ex_to<numeric>(f.op(1))));
      else
        up.push_back(print(f));
    }
    numeric k = constantValue(c);
    const bool negate = k.is_negative();
    if (negate) k = -k;
    std::string s = negate ? "(-" : "(";
    if (k.is_rational() && smallInteger(k.numer()) && smallInteger(k.denom())) {
      if (k.numer() != 1 || up.empty()) up.insert(up.begin(), number(k.numer()));
      if (k.denom() != 1) down.push_back(number(k.denom()));
    } else {
      up.insert(up.begin(), number(k));
    }
    if (up.empty()) up.push_back("1");
    for (std::size_t i = 0; i < up.size(); ++i) {
      if (i) s += '*';
      s += up[i];
    }
    for (const std::string& d : down) s += "/" + d;
    return s + ")";
  }

  std::string call(const GiNaC::function& f) const {
    const std::string name = f.get_name();
    std::string mu;
    std::size_t first = 0;
    if (name == "skstep") {
      const int k = GiNaC::ex_to<GiNaC::numeric>(f.op(0)).to_int();
      mu = "step" + std::to_string(k);
      first = 1;
    } else if (name == "skabs" || name == "abs") {
      mu = "abs";
    } else if (name == "sksgn" || name == "csgn") {
      mu = "sgn";
    } else {
      static const char* same[] = {"sin",  "cos",  "tan",  "asin",  "acos",  "atan",  "atan2", "sinh",
                                   "cosh", "tanh", "asinh", "acosh", "atanh", "exp",   "log"};
      for (const char* n : same)
        if (name == n) mu = n;
      if (mu.empty()) throw Unprintable{text(f)};
    }
    std::string s = mu + "(";
    for (std::size_t i = first; i < f.nops(); ++i) {
      if (i > first) s += ',';
      s += print(f.op(i));
    }
    return s + ")";
  }
};

// ---------------------------------------------------------------------------------------------
// muparser's functions (all of them ours, so that none of its built-ins' meanings matter)

double muSin(double x) { return std::sin(x); }
double muCos(double x) { return std::cos(x); }
double muTan(double x) { return std::tan(x); }
double muAsin(double x) { return std::asin(x); }
double muAcos(double x) { return std::acos(x); }
double muAtan(double x) { return std::atan(x); }
double muSinh(double x) { return std::sinh(x); }
double muCosh(double x) { return std::cosh(x); }
double muTanh(double x) { return std::tanh(x); }
double muAsinh(double x) { return std::asinh(x); }
double muAcosh(double x) { return std::acosh(x); }
double muAtanh(double x) { return std::atanh(x); }
double muExp(double x) { return std::exp(x); }
double muLog(double x) { return std::log(x); }
double muSqrt(double x) { return std::sqrt(x); }
double muAbs(double x) { return std::fabs(x); }
double muSgn(double x) { return x > 0 ? 1.0 : x < 0 ? -1.0 : x == 0 ? 0.0 : x; }  // NaN stays
double muAtan2(double y, double x) { return std::atan2(y, x); }

// s = (x-x0)/(x1-x0) and whether the cubic applies; NaN (returned as s) when x0 < x1 fails
inline bool stepInside(double x, double x0, double x1, double& s) {
  if (!(x0 < x1)) {
    s = std::numeric_limits<double>::quiet_NaN();
    return false;
  }
  s = (x - x0) / (x1 - x0);
  return s > 0.0 && s < 1.0;
}
double muStep0(double x, double x0, double x1) {
  double s;
  if (stepInside(x, x0, x1, s)) return s * s * (3.0 - 2.0 * s);
  return s <= 0.0 ? 0.0 : s >= 1.0 ? 1.0 : s;  // s NaN: NaN
}
double muStep1(double x, double x0, double x1) {
  double s;
  if (stepInside(x, x0, x1, s)) return 6.0 * s * (1.0 - s);
  return std::isnan(s) ? s : 0.0;
}
double muStep2(double x, double x0, double x1) {
  double s;
  if (stepInside(x, x0, x1, s)) return 6.0 - 12.0 * s;
  return std::isnan(s) ? s : 0.0;
}
double muStep3(double x, double x0, double x1) {
  double s;
  if (stepInside(x, x0, x1, s)) return -12.0;
  return std::isnan(s) ? s : 0.0;
}

// f, f', f'': muparser text, or a constant (text empty)
struct Slots {
  std::string src[3];
  double value[3] = {0.0, 0.0, 0.0};
  std::string too_long;  // why f' or f'' is not compiled (too long for muparser), or empty
};

}  // namespace

// ---------------------------------------------------------------------------------------------

struct TimeFunction::Compiled {
  double t = 0.0;
  Slots slots;
  std::unique_ptr<mu::Parser> program[3];

  explicit Compiled(const Slots& s) : slots(s) {
    for (int k = 0; k < 3; ++k) {
      if (slots.src[k].empty()) continue;
      auto p = std::make_unique<mu::Parser>();
      p->DefineVar("t", &t);
      p->DefineConst("pi", std::numbers::pi);
      p->DefineConst("inf", std::numeric_limits<double>::infinity());
      p->DefineFun("sin", muSin);
      p->DefineFun("cos", muCos);
      p->DefineFun("tan", muTan);
      p->DefineFun("asin", muAsin);
      p->DefineFun("acos", muAcos);
      p->DefineFun("atan", muAtan);
      p->DefineFun("sinh", muSinh);
      p->DefineFun("cosh", muCosh);
      p->DefineFun("tanh", muTanh);
      p->DefineFun("asinh", muAsinh);
      p->DefineFun("acosh", muAcosh);
      p->DefineFun("atanh", muAtanh);
      p->DefineFun("exp", muExp);
      p->DefineFun("log", muLog);
      p->DefineFun("sqrt", muSqrt);
      p->DefineFun("abs", muAbs);
      p->DefineFun("sgn", muSgn);
      p->DefineFun("atan2", muAtan2);
      p->DefineFun("step0", muStep0);
      p->DefineFun("step1", muStep1);
      p->DefineFun("step2", muStep2);
      p->DefineFun("step3", muStep3);
      p->SetExpr(slots.src[k]);
      p->Eval();  // compiles the bytecode now: later calls only run it
      program[k] = std::move(p);
    }
  }
  Compiled(const Compiled& o) : Compiled(o.slots) {}
};

namespace {

// All of GiNaC's work for one text; the caller holds ginacMutex(). Returns plain data only, so
// that no GiNaC object outlives the lock.
Slots symbolic(const std::string& text) {
  registerFunctions();
  const GiNaC::realsymbol t("t");
  GiNaC::ex f[3];
  try {
    Reader reader(text, t);
    f[0] = reader.read();
  } catch (const Fail& e) {
    if (e.kind == Fail::syntax)
      throw ExpressionError("expression " + quoted(text) + " does not parse: " + e.what, e.column);
    throw ExpressionError(e.what, e.column);
  }
  try {
    f[1] = f[0].diff(t);
    f[2] = f[1].diff(t);
  } catch (const std::exception& e) {
    std::string why = e.what();
    throw ExpressionError("expression " + quoted(text) + " cannot be differentiated (" +
                              why.substr(0, why.find('\n')) + ")",
                          1);
  }
  Slots out;
  for (int k = 0; k < 3; ++k) {
    const std::string which = k == 0 ? "" : k == 1 ? " (its derivative)" : " (its second derivative)";
    try {
      if (!f[k].has(t))
        out.value[k] = Printer::constantValue(f[k]).to_double();
      else
        out.src[k] = Printer(t).print(f[k]);
    } catch (const NotReal& n) {
      throw ExpressionError("expression " + quoted(text) + which + " has a part without t that is not real: " + n.what,
                            1);
    } catch (const Unprintable& u) {
      throw ExpressionError("expression " + quoted(text) + which + ": internal error, cannot evaluate " + u.what, 1);
    } catch (const std::exception& e) {
      std::string why = e.what();
      throw ExpressionError("expression " + quoted(text) + which + " cannot be evaluated (" +
                                why.substr(0, why.find('\n')) + ")",
                            1);
    }
  }
  return out;
}

}  // namespace

TimeFunction::TimeFunction() : text_("0") {}

}  // namespace skymbd

// (CLN, under GiNaC, leaks 26 bytes in its static initialisation: a sanitised build suppresses
// that in every executable, src/support/lsan_suppressions.cpp)

namespace skymbd {

TimeFunction::TimeFunction(double constant) : text_(formatDouble(constant)), constant_(constant) {}

TimeFunction TimeFunction::parse(const std::string& text) {
  std::size_t first = 0;
  while (first < text.size() && std::string(" \t\n\r\v\f").find(text[first]) != std::string::npos) ++first;
  if (first == text.size()) throw ExpressionError("empty expression", 1);
  Slots slots;
  {
    std::lock_guard<std::mutex> lock(ginacMutex());
    slots = symbolic(text);
  }
  TimeFunction tf;
  tf.text_ = text;
  if (slots.src[0].empty()) {
    tf.constant_ = slots.value[0];
    return tf;
  }
  // muparser takes expressions of up to MaxLenExpression characters; the derivatives of deeply
  // nested functions grow past that (those of 50 nested sines are products of 50 cosines). f
  // must fit; a derivative that does not is left out (NaN), for the callers that need it to refuse
  for (int k = 0; k < 3; ++k)
    if (slots.src[k].size() >= static_cast<std::size_t>(mu::MaxLenExpression)) {
      const std::string why = "expression " + quoted(text) +
                              (k == 0 ? "" : k == 1 ? ": its derivative" : ": its second derivative") +
                              " is too long to evaluate (" + std::to_string(slots.src[k].size()) +
                              " characters written out, at most " + std::to_string(mu::MaxLenExpression - 1) +
                              "): nest fewer functions";
      if (k == 0) throw ExpressionError(why, 1);
      if (slots.too_long.empty()) slots.too_long = why;
      slots.src[k].clear();
      slots.value[k] = std::numeric_limits<double>::quiet_NaN();
    }
  try {
    tf.compiled_ = std::make_unique<Compiled>(slots);
  } catch (const mu::Parser::exception_type& e) {
    throw ExpressionError("expression " + quoted(text) + ": internal error, muparser rejects '" + e.GetExpr() +
                              "': " + e.GetMsg(),
                          1);
  }
  return tf;
}

TimeFunction::TimeFunction(const TimeFunction& other)
    : text_(other.text_),
      constant_(other.constant_),
      compiled_(other.compiled_ ? std::make_unique<Compiled>(*other.compiled_) : nullptr) {}

TimeFunction::TimeFunction(TimeFunction&& other) noexcept = default;

TimeFunction& TimeFunction::operator=(const TimeFunction& other) {
  if (this != &other) {
    TimeFunction copy(other);
    *this = std::move(copy);
  }
  return *this;
}

TimeFunction& TimeFunction::operator=(TimeFunction&& other) noexcept = default;

TimeFunction::~TimeFunction() = default;

std::string TimeFunction::compiledText(int derivative) const {
  if (derivative < 0 || derivative > 2) return "";
  if (!compiled_) return derivative == 0 ? formatDouble(constant_) : "0";
  const Slots& s = compiled_->slots;
  return s.src[derivative].empty() ? formatDouble(s.value[derivative]) : s.src[derivative];
}

void TimeFunction::evalCompiled(double t, double& f, double& fd, double& fdd) const {
  Compiled& c = *compiled_;
  c.t = t;
  f = c.program[0] ? c.program[0]->Eval() : c.slots.value[0];
  fd = c.program[1] ? c.program[1]->Eval() : c.slots.value[1];
  fdd = c.program[2] ? c.program[2]->Eval() : c.slots.value[2];
}

std::string TimeFunction::derivativesError() const { return compiled_ ? compiled_->slots.too_long : std::string(); }

double TimeFunction::valueCompiled(double t) const {
  Compiled& c = *compiled_;
  c.t = t;
  return c.program[0] ? c.program[0]->Eval() : c.slots.value[0];
}

}  // namespace skymbd
