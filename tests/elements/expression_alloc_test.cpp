// TimeFunction::eval() allocates nothing after construction: operator new is replaced by a
// counting one (its own binary, not built under AddressSanitizer, which owns the allocator).
#include "elements/expression.hpp"

#include <gtest/gtest.h>

#include "alloc_counter.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace {

using skymbd::TimeFunction;

using skymbd::testing_alloc::Counting;

TEST(Counting, SeesAnAllocation) {
  Counting c;
  auto* v = new std::vector<double>(100);
  const long n = c.count();
  delete v;
  EXPECT_GE(n, 2);
}

// the counter sees muparser's allocations too (they are in libmuparser.so, through our operator new)
TEST(Counting, SeesParsing) {
  Counting c;
  const TimeFunction tf = TimeFunction::parse("sin(t)");
  EXPECT_GT(c.count(), 0);
}

TEST(TimeFunctionEval, AllocatesNothing) {
  const char* texts[] = {"5*sin(2*pi*t)",
                         "exp(-0.5*t)*log(1+t^2) + atan2(sin(t), 2+cos(t)) + sqrt(1+t^2)*t^1.5",
                         "step(sin(t), -0.5, 0, 0.5, 1)*cosh(t) + abs(t-1)*tan(t/3)", "2*pi*t", "4.25"};
  for (const char* text : texts) {
    const TimeFunction tf = TimeFunction::parse(text);
    const TimeFunction copy(tf);
    double f, fd, fdd, sum = 0;
    tf.eval(0.1, f, fd, fdd);  // warm-up (compiled at construction already)
    long n = 0;
    {
      Counting c;
      for (int i = 0; i < 1000; ++i) {
        const double t = 1e-3 * (i + 1);  // t > 0: t^1.5 has f'' = 0.75/sqrt(t)
        tf.eval(t, f, fd, fdd);
        sum += f + fd + fdd;
        copy.eval(t, f, fd, fdd);
        sum += f + fd + fdd + tf.value(t);
      }
      n = c.count();
    }
    EXPECT_EQ(n, 0) << text;
    EXPECT_TRUE(std::isfinite(sum)) << text;
  }
}

}  // namespace
