// Helpers shared by the test suites: paths, the shared data folder, running the CLI.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace wftest {

std::filesystem::path SourceDir();
// ../shared/data beside the repository, or empty when absent.
std::filesystem::path SharedDataDir();
// A fresh, empty folder under the temp dir, unique per process, test and name.
std::filesystem::path FreshTempDir(const std::string& name);

// The whole file as bytes; empty when it cannot be read.
std::string ReadFile(const std::filesystem::path& p);

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};
// Runs the built `wayfinder` binary with `args` (each shell-quoted) and captures its output.
CommandResult RunWayfinder(const std::vector<std::string>& args);

}  // namespace wftest

// Skips the current test with a one-line message when ../shared/data/<sub> is absent.
#define WF_REQUIRE_SHARED_DATA(sub)                                                      \
  do {                                                                                   \
    if (::wftest::SharedDataDir().empty() ||                                             \
        !std::filesystem::exists(::wftest::SharedDataDir() / (sub))) {                   \
      GTEST_SKIP() << "../shared/data/" << (sub) << " is absent: skipping real-data test"; \
    }                                                                                    \
  } while (0)
