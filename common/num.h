// Numbers in messages.
#pragma once

#include <charconv>
#include <string>

namespace wf {

// The shortest text that reads back as the same double: "0.1", "1000001", "1e+300", "nan", "-inf".
// For values named in error messages, where %g's six digits would print an out-of-range 1000001 as the
// limit itself (1e+06).
inline std::string Num(double v) {
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace wf
