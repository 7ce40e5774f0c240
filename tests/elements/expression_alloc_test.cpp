#include "elements/expression.hpp"
#include <gtest/gtest.h>
TEST(Placeholder, Builds) { EXPECT_EQ(skymbd::TimeFunction(2.0).value(0), 2.0); }
