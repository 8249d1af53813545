// Text as read from plans and signs: room numbers and landmark words compare case-blind.
#pragma once

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <string>

namespace wf {

// `s` in capitals (ASCII; other bytes unchanged).
inline std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// Whether `a` and `b` are the same text but for case ("605a" and "605A").
inline bool SameTextIgnoringCase(const std::string& a, const std::string& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::toupper(static_cast<unsigned char>(x)) == std::toupper(static_cast<unsigned char>(y));
         });
}

// `v` printed with a printf format for one double ("%.2f m"); at most 63 characters.
inline std::string FormatNumber(const char* format, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), format, v);
  return b;
}

}  // namespace wf
