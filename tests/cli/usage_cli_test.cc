// A bad flag or value on any subcommand is one line naming it, exit 2; --help still prints the help.
#include <gtest/gtest.h>

#include <algorithm>

#include "tests/support/test_support.h"

namespace {

TEST(UsageCli, ABadFlagOrValueIsOneLineNamingIt) {
  struct Case {
    std::vector<std::string> args;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {{"render", "--fovy-deg", "abc"}, "--fovy-deg = abc (see wayfinder render --help)"},
      {{"render", "--width", "12x"}, "--width = 12x"},
      {{"run"}, "scenarios is required (see wayfinder run --help)"},
      {{"world", "generate", "--seed", "-"}, "--seed"},
      {{"world"}, "(see wayfinder world --help)"},
  };
  for (const Case& c : cases) {
    const wftest::CommandResult r = wftest::RunWayfinder(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args.front() << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("wayfinder: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
  }
  const wftest::CommandResult help = wftest::RunWayfinder({"render", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--camera-pose"), std::string::npos);
}

}  // namespace
