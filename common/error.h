// The two error channels of Wayfinder, written down once.
//
// 1. The caller's bad input (a missing file, a malformed option, an unknown camera name): throw
//    `wf::InputError` with a one-line message a user can act on. It names the file or field, what was
//    found and what was expected, e.g. `render.width = 0: must be in [1, 8192]`. The command line prints
//    it as `wayfinder: <message>` and exits with status 2.
// 2. Our own bug (a broken internal invariant): `WF_DEMAND(cond)` prints the condition with file and line
//    and aborts. Never use it for anything a user can cause.
//
// Expected outcomes ("no route", "lost", "goal reached") are neither: they are typed results.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace wf {

// Bad input from outside the program: files, options, command-line arguments, devices.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A failure of the environment the program needs (no EGL display, a device that went away). Also
// reported as one line; the command line exits with status 3.
class EnvironmentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] inline void DemandFailed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "wayfinder internal error: %s:%d: WF_DEMAND(%s) failed\n", file, line,
               condition);
  std::abort();
}

}  // namespace wf

#define WF_DEMAND(condition) \
  ((condition) ? static_cast<void>(0) : ::wf::DemandFailed(#condition, __FILE__, __LINE__))
