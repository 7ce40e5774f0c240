// TimeFunction: f, f', f'' of expressions of t against closed forms written here; the syntax and
// its precedence; ADAMS' step at and between its ends; constants; copies; errors and columns.
// (No allocation in eval(): expression_alloc_test.cpp.)
#include "elements/expression.hpp"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

namespace {

using skymbd::ExpressionError;
using skymbd::TimeFunction;
using Fn = std::function<double(double)>;
constexpr double pi = std::numbers::pi;

// relative 1e-12, absolute 1e-12 near zero
void expectClose(double got, double want, const std::string& what) {
  const double tol = 1e-12 * std::max(1.0, std::fabs(want));
  EXPECT_NEAR(got, want, tol) << what;
}

struct Case {
  std::string text;
  Fn f, fd, fdd;
  std::vector<double> ts;
};

void check(const Case& c) {
  SCOPED_TRACE(c.text);
  const TimeFunction tf = TimeFunction::parse(c.text);
  EXPECT_FALSE(tf.isConstant());
  EXPECT_EQ(tf.text(), c.text);
  for (double t : c.ts) {
    double f = 0, fd = 0, fdd = 0;
    tf.eval(t, f, fd, fdd);
    const std::string at = " at t = " + std::to_string(t) + "; compiled: " + tf.compiledText(0) + " | " +
                           tf.compiledText(1) + " | " + tf.compiledText(2);
    expectClose(f, c.f(t), "f" + at);
    expectClose(fd, c.fd(t), "f'" + at);
    expectClose(fdd, c.fdd(t), "f''" + at);
    EXPECT_EQ(tf.value(t), f);
  }
}

const std::vector<double> kAll = {-2.7, -1.3, -0.4, 0.0, 0.05, 0.3, 0.77, 1.9, 3.2};
const std::vector<double> kPositive = {0.05, 0.3, 0.77, 1.0, 1.9, 3.2, 11.0};

TEST(TimeFunction, Polynomials) {
  check({"3*t^4 - 2*t^3 + 0.5*t^2 - 7*t + 1.25",
         [](double t) { return 3 * t * t * t * t - 2 * t * t * t + 0.5 * t * t - 7 * t + 1.25; },
         [](double t) { return 12 * t * t * t - 6 * t * t + t - 7; },
         [](double t) { return 36 * t * t - 12 * t + 1; }, kAll});
  check({"(t - 1)*(t + 2)^2", [](double t) { return (t - 1) * (t + 2) * (t + 2); },
         [](double t) { return (t + 2) * (t + 2) + 2 * (t - 1) * (t + 2); },
         [](double t) { return 2 * (t + 2) + 2 * (t + 2) + 2 * (t - 1); }, kAll});
  check({"1e-3*t^3/6", [](double t) { return 1e-3 * t * t * t / 6; }, [](double t) { return 1e-3 * t * t / 2; },
         [](double t) { return 1e-3 * t; }, kAll});
}

// numbers are the doubles they denote, and GiNaC's arithmetic on them is exact
TEST(TimeFunction, DerivativesTooLongToEvaluateAreLeftOutAndSaidWhy) {
  // 50 nested sines: f fits, f'' is written out in 328801 characters, past muparser's 20000
  std::string s = "t";
  for (int k = 0; k < 50; ++k) s = "sin(" + s + ")";
  const TimeFunction f = TimeFunction::parse(s);
  double x = 0.3;
  for (int k = 0; k < 50; ++k) x = std::sin(x);
  EXPECT_NEAR(f.value(0.3), x, 1e-15);
  EXPECT_NE(f.derivativesError().find("its second derivative is too long to evaluate (328801 characters written out, at "
                                      "most 19999)"),
            std::string::npos)
      << f.derivativesError();
  double v = 0.0, vd = 0.0, vdd = 0.0;
  f.eval(0.3, v, vd, vdd);
  EXPECT_NEAR(v, x, 1e-15);
  EXPECT_TRUE(std::isnan(vdd));
  EXPECT_EQ(TimeFunction::parse("sin(sin(t))").derivativesError(), "");
  const TimeFunction copy = f;  // the reason goes with a copy
  EXPECT_EQ(copy.derivativesError(), f.derivativesError());
}

TEST(TimeFunction, HalfTSquaredIsExact) {
  const TimeFunction tf = TimeFunction::parse("0.5*t^2");
  for (double t : kAll) {
    double f, fd, fdd;
    tf.eval(t, f, fd, fdd);
    EXPECT_EQ(f, 0.5 * t * t);
    EXPECT_EQ(fd, t);
    EXPECT_EQ(fdd, 1.0);
  }
}

TEST(TimeFunction, SinCos) {
  check({"5*sin(2*pi*t)", [](double t) { return 5 * std::sin(2 * pi * t); },
         [](double t) { return 10 * pi * std::cos(2 * pi * t); },
         [](double t) { return -20 * pi * pi * std::sin(2 * pi * t); }, kAll});
  check({"sin(3*t)*cos(2*t)", [](double t) { return std::sin(3 * t) * std::cos(2 * t); },
         [](double t) { return 3 * std::cos(3 * t) * std::cos(2 * t) - 2 * std::sin(3 * t) * std::sin(2 * t); },
         [](double t) { return -13 * std::sin(3 * t) * std::cos(2 * t) - 12 * std::cos(3 * t) * std::sin(2 * t); },
         kAll});
  check({"2*pi*t", [](double t) { return 2 * pi * t; }, [](double) { return 2 * pi; }, [](double) { return 0.0; },
         kAll});
  // the parts without t are one number each; a constant derivative is not compiled at all
  const TimeFunction tf = TimeFunction::parse("2*pi*t");
  EXPECT_EQ(tf.compiledText(0), "(6.283185307179586*t)");
  EXPECT_EQ(tf.compiledText(1), "6.283185307179586");
  EXPECT_EQ(tf.compiledText(2), "0");
}

TEST(TimeFunction, ExpLog) {
  check({"exp(-0.5*t)*log(1+t^2)", [](double t) { return std::exp(-0.5 * t) * std::log(1 + t * t); },
         [](double t) {
           const double a = std::exp(-0.5 * t), L = std::log(1 + t * t), L1 = 2 * t / (1 + t * t);
           return -0.5 * a * L + a * L1;
         },
         [](double t) {
           const double a = std::exp(-0.5 * t), L = std::log(1 + t * t), L1 = 2 * t / (1 + t * t),
                        L2 = (2 - 2 * t * t) / ((1 + t * t) * (1 + t * t));
           return 0.25 * a * L - a * L1 + a * L2;
         },
         kAll});
  check({"log(t)", [](double t) { return std::log(t); }, [](double t) { return 1 / t; },
         [](double t) { return -1 / (t * t); }, kPositive});
  check({"2^t", [](double t) { return std::pow(2.0, t); }, [](double t) { return std::log(2.0) * std::pow(2.0, t); },
         [](double t) { return std::log(2.0) * std::log(2.0) * std::pow(2.0, t); }, kAll});
}

TEST(TimeFunction, Sqrt) {
  check({"sqrt(1+t^2)", [](double t) { return std::sqrt(1 + t * t); },
         [](double t) { return t / std::sqrt(1 + t * t); },
         [](double t) { return 1 / ((1 + t * t) * std::sqrt(1 + t * t)); }, kAll});
  check({"sqrt(t)", [](double t) { return std::sqrt(t); }, [](double t) { return 0.5 / std::sqrt(t); },
         [](double t) { return -0.25 / (t * std::sqrt(t)); }, kPositive});
}

TEST(TimeFunction, Atan2) {
  // d atan2(y, x) = (x y' - y x') / (x^2 + y^2); here x y' - y x' = 1 + 2 cos t, x^2 + y^2 = 5 + 4 cos t
  check({"atan2(sin(t), 2 + cos(t))", [](double t) { return std::atan2(std::sin(t), 2 + std::cos(t)); },
         [](double t) { return (1 + 2 * std::cos(t)) / (5 + 4 * std::cos(t)); },
         [](double t) { return -6 * std::sin(t) / ((5 + 4 * std::cos(t)) * (5 + 4 * std::cos(t))); }, kAll});
  // second and third quadrants: x < 0
  check({"atan2(t, -2)", [](double t) { return std::atan2(t, -2.0); }, [](double t) { return -2 / (4 + t * t); },
         [](double t) { return 4 * t / ((4 + t * t) * (4 + t * t)); }, {-2.7, -1.3, -0.4, 0.05, 0.3, 1.9}});
  check({"atan2(2, t)", [](double t) { return std::atan2(2.0, t); }, [](double t) { return -2 / (4 + t * t); },
         [](double t) { return 4 * t / ((4 + t * t) * (4 + t * t)); }, kAll});
}

TEST(TimeFunction, Tan) {
  check({"tan(t/2)", [](double t) { return std::tan(t / 2); },
         [](double t) { return 0.5 * (1 + std::tan(t / 2) * std::tan(t / 2)); },
         [](double t) { return 0.5 * std::tan(t / 2) * (1 + std::tan(t / 2) * std::tan(t / 2)); },
         {-2.7, -1.3, -0.4, 0.0, 0.3, 1.9}});
  check({"tanh(2*t)", [](double t) { return std::tanh(2 * t); },
         [](double t) { return 2 / (std::cosh(2 * t) * std::cosh(2 * t)); },
         [](double t) { return -8 * std::tanh(2 * t) / (std::cosh(2 * t) * std::cosh(2 * t)); }, kAll});
}

TEST(TimeFunction, NonIntegerPowers) {
  check({"t^1.5", [](double t) { return std::pow(t, 1.5); }, [](double t) { return 1.5 * std::sqrt(t); },
         [](double t) { return 0.75 / std::sqrt(t); }, kPositive});
  check({"(1+t^2)^(-0.3)", [](double t) { return std::pow(1 + t * t, -0.3); },
         [](double t) { return -0.6 * t * std::pow(1 + t * t, -1.3); },
         [](double t) { return -0.6 * std::pow(1 + t * t, -1.3) + 1.56 * t * t * std::pow(1 + t * t, -2.3); }, kAll});
  check({"t^0.1", [](double t) { return std::pow(t, 0.1); }, [](double t) { return 0.1 * std::pow(t, -0.9); },
         [](double t) { return -0.09 * std::pow(t, -1.9); }, kPositive});
  check({"(2+t)^(1/3)", [](double t) { return std::cbrt(2 + t); },
         [](double t) { return std::cbrt(2 + t) / (3 * (2 + t)); },
         [](double t) { return -2 * std::cbrt(2 + t) / (9 * (2 + t) * (2 + t)); }, {-1.3, -0.4, 0.0, 0.3, 1.9, 11.0}});
  check({"t^t", [](double t) { return std::pow(t, t); },
         [](double t) { return std::pow(t, t) * (std::log(t) + 1); },
         [](double t) { return std::pow(t, t) * ((std::log(t) + 1) * (std::log(t) + 1) + 1 / t); }, kPositive});
}

TEST(TimeFunction, NestedCompositions) {
  check({"exp(sin(t^2))", [](double t) { return std::exp(std::sin(t * t)); },
         [](double t) { return 2 * t * std::cos(t * t) * std::exp(std::sin(t * t)); },
         [](double t) {
           const double c = std::cos(t * t), s = std::sin(t * t);
           return std::exp(s) * (4 * t * t * c * c + 2 * c - 4 * t * t * s);
         },
         kAll});
  check({"log(cosh(t))", [](double t) { return std::log(std::cosh(t)); }, [](double t) { return std::tanh(t); },
         [](double t) { return 1 / (std::cosh(t) * std::cosh(t)); }, kAll});
  check({"asin(t/2) + acos(t/3) + atan(2*t)",
         [](double t) { return std::asin(t / 2) + std::acos(t / 3) + std::atan(2 * t); },
         [](double t) { return 1 / std::sqrt(4 - t * t) - 1 / std::sqrt(9 - t * t) + 2 / (1 + 4 * t * t); },
         [](double t) {
           return t / std::pow(4 - t * t, 1.5) - t / std::pow(9 - t * t, 1.5) -
                  16 * t / ((1 + 4 * t * t) * (1 + 4 * t * t));
         },
         {-1.3, -0.4, 0.0, 0.05, 0.3, 0.77, 1.9}});
  check({"sinh(t)*tanh(t)", [](double t) { return std::sinh(t) * std::tanh(t); },
         [](double t) { return std::sinh(t) + std::sinh(t) / (std::cosh(t) * std::cosh(t)); },
         [](double t) {
           const double c = std::cosh(t), s = std::sinh(t);
           return c + (c * c - 2 * s * s) / (c * c * c);
         },
         kAll});
}

TEST(TimeFunction, Abs) {
  check({"abs(t - 1)*t", [](double t) { return std::fabs(t - 1) * t; },
         [](double t) { return t > 1 ? 2 * t - 1 : 1 - 2 * t; }, [](double t) { return t > 1 ? 2.0 : -2.0; },
         {-2.7, -0.4, 0.3, 0.77, 1.9, 3.2}});
  double f, fd, fdd;
  TimeFunction::parse("abs(t)").eval(0.0, f, fd, fdd);
  EXPECT_EQ(f, 0.0);
  EXPECT_EQ(fd, 0.0);  // sgn(0), not 0/0
  EXPECT_EQ(fdd, 0.0);
}

// precedence: ^ above unary minus above * / above + -; ^ right-associative
TEST(TimeFunction, Precedence) {
  const double t = 0.7;
  struct P {
    const char* text;
    double want;
  };
  const P ps[] = {
      {"2*-t+3", 3 - 2 * t},
      {"-t^2", -(t * t)},
      {"2^3^2", 512},
      {"t^-2*3", 3 / (t * t)},
      {"2^-t*3", 3 * std::pow(2.0, -t)},
      {"-2^2 + t", -4 + t},
      {"1/2/4*t", t / 8},
      {"t-1-2", t - 3},
      {"t - (1 - 2)", t + 1},
      {"+t", t},
      {"- -t", t},
      {"((t))", t},
      {"2 * t ^ 2", 2 * t * t},
      {"t\t*\n2", 2 * t},
      {".5*t + 5.*t + 1E1*t + 2.5e-1*t", (0.5 + 5 + 10 + 0.25) * t},
  };
  for (const P& p : ps) expectClose(TimeFunction::parse(p.text).value(t), p.want, p.text);
}

// step(t, 1, 0.5, 3, 2.5): s = (t-1)/2, f = 0.5 + 2 s^2 (3-2s), f' = 6 s (1-s), f'' = 3 - 6 s
TEST(TimeFunction, StepBetweenAndAtItsEnds) {
  const TimeFunction tf = TimeFunction::parse("step(t, 1, 0.5, 3, 2.5)");
  EXPECT_FALSE(tf.isConstant());
  double f, fd, fdd;
  for (double t : {1.2, 1.5, 2.0, 2.6, 2.99}) {
    const double s = (t - 1) / 2;
    tf.eval(t, f, fd, fdd);
    expectClose(f, 0.5 + 2 * s * s * (3 - 2 * s), "f");
    expectClose(fd, 6 * s * (1 - s), "f'");
    expectClose(fdd, 3 - 6 * s, "f''");
  }
  tf.eval(2.0, f, fd, fdd);  // mid-way
  expectClose(f, 1.5, "f(2)");
  expectClose(fd, 1.5, "f'(2)");
  expectClose(fdd, 0.0, "f''(2)");
  // outside and at the ends: flat
  for (double t : {-5.0, 0.0, 1.0}) {
    tf.eval(t, f, fd, fdd);
    EXPECT_EQ(f, 0.5) << t;
    EXPECT_EQ(fd, 0.0) << t;
    EXPECT_EQ(fdd, 0.0) << t;
  }
  for (double t : {3.0, 4.0, 1e6}) {
    tf.eval(t, f, fd, fdd);
    EXPECT_EQ(f, 2.5) << t;
    EXPECT_EQ(fd, 0.0) << t;
    EXPECT_EQ(fdd, 0.0) << t;
  }
  // f and f' continuous at t0 = 1 and t1 = 3; f'' jumps by 3 (inside the cubic: 3 at s = 0, -3 at s = 1)
  const double e = 1e-9;
  for (double t0 : {1.0, 3.0}) {
    double fl, fdl, fddl, fr, fdr, fddr;
    tf.eval(t0 - e, fl, fdl, fddl);
    tf.eval(t0 + e, fr, fdr, fddr);
    EXPECT_NEAR(fl, fr, 1e-8) << t0;
    EXPECT_NEAR(fdl, fdr, 1e-8) << t0;
    EXPECT_NEAR(std::fabs(fddl - fddr), 3.0, 1e-8) << t0;
  }
}

TEST(TimeFunction, StepOfAnExpression) {
  // s = sin t + 0.5 on [-0.5, 0.5]: f = S(s), f' = S'(s) cos t, f'' = S''(s) cos^2 t - S'(s) sin t
  const auto S = [](double s) { return s <= 0 ? 0.0 : s >= 1 ? 1.0 : s * s * (3 - 2 * s); };
  const auto S1 = [](double s) { return s <= 0 || s >= 1 ? 0.0 : 6 * s * (1 - s); };
  const auto S2 = [](double s) { return s <= 0 || s >= 1 ? 0.0 : 6 - 12 * s; };
  check({"step(sin(t), -0.5, 0, 0.5, 1)", [&](double t) { return S(std::sin(t) + 0.5); },
         [&](double t) { return S1(std::sin(t) + 0.5) * std::cos(t); },
         [&](double t) {
           const double s = std::sin(t) + 0.5;
           return S2(s) * std::cos(t) * std::cos(t) - S1(s) * std::sin(t);
         },
         {-2.0, -0.4, -0.1, 0.0, 0.2, 0.45, 1.2, 2.5}});
  // h0 and h1 may be expressions of t: step(t, 0, t, 1, t^2) = t + (t^2 - t) S(t)
  check({"step(t, 0, t, 1, t^2)", [&](double t) { return t + (t * t - t) * S(t); },
         [&](double t) { return 1 + (2 * t - 1) * S(t) + (t * t - t) * S1(t); },
         [&](double t) { return 2 * S(t) + 2 * (2 * t - 1) * S1(t) + (t * t - t) * S2(t); },
         {-1.0, 0.2, 0.5, 0.9, 1.5}});
  // x0 and x1 too: s does not change, nor does f
  const TimeFunction moving = TimeFunction::parse("step(t, t - 1, 0, t + 1, 1)");
  double f, fd, fdd;
  moving.eval(0.3, f, fd, fdd);
  expectClose(f, 0.5, "f");
  expectClose(fd, 0.0, "f'");
  expectClose(fdd, 0.0, "f''");
  // x0 >= x1 at some t: NaN there
  const TimeFunction crossing = TimeFunction::parse("step(1, t, 0, 2, 1)");
  EXPECT_NEAR(crossing.value(0.0), 0.5, 1e-15);
  EXPECT_TRUE(std::isnan(crossing.value(3.0)));
}

TEST(TimeFunction, Constants) {
  EXPECT_TRUE(TimeFunction().isConstant());
  EXPECT_EQ(TimeFunction().value(3.0), 0.0);
  EXPECT_EQ(TimeFunction().text(), "0");
  const TimeFunction c(2.5);
  EXPECT_TRUE(c.isConstant());
  double f = 1, fd = 1, fdd = 1;
  c.eval(7.0, f, fd, fdd);
  EXPECT_EQ(f, 2.5);
  EXPECT_EQ(fd, 0.0);
  EXPECT_EQ(fdd, 0.0);
  // the text reads back as the same double
  for (double v : {0.1, 1.0 / 3.0, -2.5e-300, 6.02214076e23, 5.0}) {
    const TimeFunction k(v);
    double back = 0;
    std::from_chars(k.text().data(), k.text().data() + k.text().size(), back);
    EXPECT_EQ(back, v) << k.text();
    EXPECT_EQ(TimeFunction::parse(k.text()).value(0.0), v) << k.text();
  }
  EXPECT_EQ(TimeFunction(0.1).text(), "0.1");
  struct K {
    const char* text;
    double want;
  };
  const K ks[] = {{"5", 5.0},           {"2*pi", 2 * pi},   {"sin(pi/6)", 0.5},   {"1e-3", 1e-3},
                  {"t - t", 0.0},       {"t/t", 1.0},       {"exp(log(3))", 3.0}, {"step(0.5, 0, 1, 1, 3)", 2.0},
                  {"atan2(1, 1)", pi / 4}, {"-0.1", -0.1},  {"abs(-3)", 3.0},     {"sqrt(2)^2", 2.0}};
  for (const K& k : ks) {
    const TimeFunction tf = TimeFunction::parse(k.text);
    EXPECT_TRUE(tf.isConstant()) << k.text;
    EXPECT_EQ(tf.text(), k.text);
    tf.eval(1.7, f, fd, fdd);
    EXPECT_NEAR(f, k.want, 1e-15 * std::max(1.0, std::fabs(k.want))) << k.text;
    EXPECT_EQ(fd, 0.0) << k.text;
    EXPECT_EQ(fdd, 0.0) << k.text;
  }
}

TEST(TimeFunction, NotFiniteValuesAreReturnedAsTheyAre) {
  double f, fd, fdd;
  const TimeFunction lg = TimeFunction::parse("log(t)");
  lg.eval(-1.0, f, fd, fdd);
  EXPECT_TRUE(std::isnan(f));
  EXPECT_EQ(fd, -1.0);
  lg.eval(0.0, f, fd, fdd);
  EXPECT_EQ(f, -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isinf(fd));
  EXPECT_TRUE(std::isinf(TimeFunction::parse("1/t").value(0.0)));
  EXPECT_TRUE(std::isnan(TimeFunction::parse("sqrt(t)").value(-1.0)));
  EXPECT_TRUE(std::isnan(TimeFunction::parse("asin(t)").value(2.0)));
}

TEST(TimeFunction, CopyOutlivesTheOriginal) {
  auto original = std::make_unique<TimeFunction>(TimeFunction::parse("5*sin(2*pi*t) + t^2"));
  TimeFunction copy(*original);
  TimeFunction assigned;
  assigned = *original;
  original.reset();
  for (const TimeFunction* tf : {&copy, &assigned}) {
    double f, fd, fdd;
    tf->eval(0.3, f, fd, fdd);
    expectClose(f, 5 * std::sin(0.6 * pi) + 0.09, "f");
    expectClose(fd, 10 * pi * std::cos(0.6 * pi) + 0.6, "f'");
    expectClose(fdd, -20 * pi * pi * std::sin(0.6 * pi) + 2, "f''");
    EXPECT_EQ(tf->text(), "5*sin(2*pi*t) + t^2");
  }
  TimeFunction moved(std::move(copy));
  expectClose(moved.value(0.3), 5 * std::sin(0.6 * pi) + 0.09, "moved");
  copy = TimeFunction(4.0);  // a moved-from object can be assigned again
  EXPECT_EQ(copy.value(0.0), 4.0);
}

// a copy is independent: the original and its copy evaluated on two threads at once
TEST(TimeFunction, CopiesOnTwoThreads) {
  const TimeFunction a = TimeFunction::parse("exp(sin(t^2)) + step(t, 0, 0, 1, 2)");
  const TimeFunction b(a);
  std::vector<double> ta(20000), tb(20000);
  std::thread other([&] {
    for (std::size_t i = 0; i < tb.size(); ++i) tb[i] = b.value(1e-4 * static_cast<double>(i));
  });
  for (std::size_t i = 0; i < ta.size(); ++i) ta[i] = a.value(1e-4 * static_cast<double>(ta.size() - 1 - i));
  other.join();
  for (std::size_t i = 0; i < ta.size(); ++i) ASSERT_EQ(ta[ta.size() - 1 - i], tb[i]) << i;
}

// parse() on several threads at once (GiNaC itself is not thread-safe: a mutex inside)
TEST(TimeFunction, ParsesOnSeveralThreads) {
  std::vector<std::thread> threads;
  std::vector<double> got(4);
  for (int k = 0; k < 4; ++k)
    threads.emplace_back([k, &got] {
      double sum = 0;
      for (int i = 0; i < 25; ++i)
        sum += TimeFunction::parse("sin(" + std::to_string(k + 1) + "*t)^2 + " + std::to_string(i)).value(0.5);
      got[static_cast<std::size_t>(k)] = sum;
    });
  for (auto& th : threads) th.join();
  for (int k = 0; k < 4; ++k) {
    const double s = std::sin((k + 1) * 0.5);
    expectClose(got[static_cast<std::size_t>(k)], 25 * s * s + 300, "thread " + std::to_string(k));
  }
}

struct Bad {
  std::string text;
  std::string message;  // a part of what()
  int column;
};

void PrintTo(const Bad& b, std::ostream* os) { *os << '"' << b.text.substr(0, 40) << '"'; }

class Errors : public ::testing::TestWithParam<Bad> {};

TEST_P(Errors, MessageAndColumn) {
  const Bad& b = GetParam();
  try {
    TimeFunction::parse(b.text);
    FAIL() << "accepted: " << b.text;
  } catch (const ExpressionError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(b.message), std::string::npos) << what;
    EXPECT_EQ(e.column(), b.column) << what;
    for (char c : what) EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20 || c == 0x7f) << what;
  }
}

INSTANTIATE_TEST_SUITE_P(
    TimeFunction, Errors,
    ::testing::Values(
        Bad{"x*t", "unknown variable 'x' in expression 'x*t'", 1},
        Bad{"2*t + foo(t)", "unknown function 'foo' in expression '2*t + foo(t)'", 7},
        Bad{"e*t", "unknown variable 'e'", 1},     // no constant e: exp(1)
        Bad{"Pi*t", "unknown variable 'Pi'", 1},   // GiNaC's literals are not ours
        Bad{"I*t", "unknown variable 'I'", 1},
        Bad{"SIN(t)", "unknown function 'SIN'", 1},  // case-sensitive
        Bad{"t(2)", "'t' is not a function", 1},
        Bad{"0^0 + t", "0^0 is not defined, at column 2", 2},
        Bad{"sin*t", "function 'sin' without its arguments", 1},
        Bad{"5*sin(", "expression '5*sin(' does not parse: '(' at column 6 is not closed", 6},
        Bad{"(t + (1 - t)", "'(' at column 1 is not closed", 1},
        Bad{"sin(t))", "')' without '(' at column 7", 7},
        Bad{"t)", "')' without '('", 2},
        Bad{"()", "unexpected ')'", 2},
        Bad{"", "empty expression", 1},
        Bad{" \t ", "empty expression", 1},
        Bad{"2*t 3", "missing operator before '3' at column 5", 5},
        Bad{"2t", "missing operator before 't'", 2},
        Bad{"t + 1 )", "')' without '('", 7},
        Bad{"t+", "nothing after '+'", 2},
        Bad{"*t", "unexpected '*'", 1},
        Bad{"2**t", "unexpected '*' at column 3", 3},
        Bad{"t,1", "',' outside a function's arguments", 2},
        Bad{"sin(t, 1)", "function 'sin' takes 1 argument, not 2", 1},
        Bad{"t + atan2(t)", "function 'atan2' takes 2 arguments, not 1", 5},
        Bad{"step(t, 0, 1, 1)", "function 'step' takes 5 arguments, not 4", 1},
        Bad{"1 + step(t, 2, 0, 1, 1)", "needs x0 < x1, here x0 = 2 and x1 = 1", 5},
        Bad{"t$2", "unexpected character '$' at column 2", 2},
        Bad{"t#comment", "unexpected character '#'", 2},
        Bad{"t == 1", "unexpected character '='", 3},
        Bad{std::string("t\x01"), "unexpected character '\\x01'", 2},
        Bad{"t\xc3\xa9", "unexpected character '\xc3\xa9'", 2},
        Bad{"t +\n  x", "unknown variable 'x' in expression 't +   x'", 7},  // one line
        Bad{"1e", "bad number '1e'", 1},
        Bad{"2*1e+", "bad number '1e+'", 3},
        Bad{"1e999*t", "number '1e999' is out of range", 1},
        Bad{"1.2.3", "missing operator before '.3'", 4},
        Bad{"t/0", "division by zero at column 2", 2},
        Bad{"t + 0^-1", "division by zero", 6},
        Bad{"log(0)*t", "cannot be evaluated at column 1: log_eval(): log(0)", 1},
        Bad{"sqrt(-4)*t", "has a part without t that is not real: 2*I", 1},
        Bad{"asin(2)*sin(t)", "has a part without t that is not real: asin(2)", 1},
        Bad{"log(-2)", "not real", 1},
        Bad{std::string(300, '(') + "t" + std::string(300, ')'), "nesting deeper than 200 at column 201", 201}));

TEST(TimeFunction, ErrorIsARuntimeError) {
  try {
    TimeFunction::parse("x");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "unknown variable 'x' in expression 'x'");
  }
  const ExpressionError e("a\nb", 0);
  EXPECT_STREQ(e.what(), "a b");
  EXPECT_EQ(e.column(), 1);
}

}  // namespace
