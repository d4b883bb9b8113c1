// Unit test for src/common/dispatch.h: every combination of run-time flags reaches the instance
// compiled for exactly those flags, in the order given.
#include "common/dispatch.h"

#include <gtest/gtest.h>

namespace {
template <bool A, bool B, bool C> int code() { return (A ? 100 : 0) + (B ? 10 : 0) + (C ? 1 : 0); }
}    // namespace

TEST(Dispatch, EachFlagCombinationCallsItsOwnInstance)
{
  for (int a = 0; a < 2; a++)
    for (int b = 0; b < 2; b++)
      for (int c = 0; c < 2; c++) {
        const int got = PDEM::with_flags([](auto x, auto y, auto z) { return code<x(), y(), z()>(); }, a == 1, b == 1,
                                         c == 1);
        EXPECT_EQ(got, 100 * a + 10 * b + c);
      }
  // A single flag, and a callable that returns nothing but records what it saw.
  bool seen = false;
  PDEM::with_flags([&](auto on) { seen = decltype(on)::value; }, true);
  EXPECT_TRUE(seen);
}
