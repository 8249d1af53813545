// Property checks for the libFuzzer harnesses under fuzz/. A failed property is a bug the fuzzer
// found: Check prints which property on stderr and aborts, so libFuzzer reports a crash and saves
// the input that caused it.
#pragma once

#include <errno.h>  // program_invocation_short_name (glibc)

#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/error.h"

namespace fuzz {

// Unless ok, prints "<program>: property failed: <what>" and aborts.
inline void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "%s: property failed: %s\n", program_invocation_short_name, what);
    std::abort();
  }
}

// The contract of every InputError a reader throws: the message starts with "<source>:" and is one
// line.
inline void CheckMessage(const wf::InputError& e, const std::string& source) {
  const std::string m = e.what();
  Check(m.rfind(source + ":", 0) == 0, "message starts with the source name");
  Check(m.find('\n') == std::string::npos, "message is one line");
}

}  // namespace fuzz
