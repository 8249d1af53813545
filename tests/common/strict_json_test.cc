// wf::StrictJson: integers that do not fit an int are refused, not wrapped.
#include "common/strict_json.h"

#include <gtest/gtest.h>

namespace wf {
namespace {

TEST(StrictJson, IntRefusesValuesThatWouldWrap) {
  const StrictJson r("x.json");
  EXPECT_EQ(r.Int(nlohmann::json::parse("2147483647"), "a"), 2147483647);
  EXPECT_EQ(r.Int(nlohmann::json::parse("-2147483648"), "a"), -2147483648);
  for (const char* text : {"4294967397", "2147483648", "-2147483649", "18446744073709551615"}) {
    try {
      r.Int(nlohmann::json::parse(text), "image.width");
      FAIL() << text << " accepted";
    } catch (const InputError& e) {
      EXPECT_STREQ(e.what(), "x.json: image.width: expected an integer in [-2147483648, 2147483647]");
    }
  }
  EXPECT_THROW(r.Int(nlohmann::json::parse("1.5"), "a"), InputError);
}

}  // namespace
}  // namespace wf
