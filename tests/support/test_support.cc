#include "tests/support/test_support.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "common/atomic_file.h"
#include "common/error.h"

namespace wftest {
namespace {

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

}  // namespace

std::string ReadFile(const std::filesystem::path& p) {
  try {
    return wf::ReadWholeFile(p);
  } catch (const wf::InputError&) {
    return {};
  }
}

std::filesystem::path SourceDir() { return WAYFINDER_SOURCE_DIR; }

std::filesystem::path SharedDataDir() {
  const std::filesystem::path p = SourceDir().parent_path() / "shared" / "data";
  return std::filesystem::is_directory(p) ? p : std::filesystem::path();
}

std::filesystem::path FreshTempDir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string test = info ? std::string(info->test_suite_name()) + "." + info->name() : "global";
  // The pid keeps concurrent runs of the same test (two checkouts, ctest --repeat) apart.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "wayfinder_tests" /
                                    std::to_string(::getpid()) / test / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

CommandResult RunWayfinder(const std::vector<std::string>& args) {
  const std::filesystem::path dir = FreshTempDir("cli_capture");
  std::string cmd = ShellQuote(WAYFINDER_BINARY);
  for (const std::string& a : args) cmd += " " + ShellQuote(a);
  cmd += " >" + ShellQuote((dir / "out.txt").string()) + " 2>" + ShellQuote((dir / "err.txt").string());
  const int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = ReadFile(dir / "out.txt");
  r.err = ReadFile(dir / "err.txt");
  return r;
}

}  // namespace wftest
