#include "common/num.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace {

// The text reads back as the same double and is no longer than it must be; %g's six digits would show
// 1000001 as 1e+06, the very limit it exceeds.
TEST(Num, ShortestTextThatReadsBackExactly) {
  EXPECT_EQ(wf::Num(1000001), "1000001");
  EXPECT_EQ(wf::Num(0.1), "0.1");
  EXPECT_EQ(wf::Num(0.7717287488061128), "0.7717287488061128");
  EXPECT_EQ(wf::Num(86400), "86400");
  EXPECT_EQ(wf::Num(-1), "-1");
  EXPECT_EQ(wf::Num(0), "0");
  EXPECT_EQ(wf::Num(1e9), "1e+09");
  EXPECT_EQ(wf::Num(1e300), "1e+300");
  EXPECT_EQ(wf::Num(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(wf::Num(-std::numeric_limits<double>::infinity()), "-inf");
  for (double v : {0.1 + 0.2, 1.0 / 3.0, 6.02214076e23, -2.5e-308, std::numeric_limits<double>::max()}) {
    EXPECT_EQ(std::stod(wf::Num(v)), v) << wf::Num(v);
  }
}

}  // namespace
