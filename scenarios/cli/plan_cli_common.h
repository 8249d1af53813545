// Shared by the `wayfinder plan ...` subcommands.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace wfcli {

// Tesseract's OpenMP threads make small crops ~10x slower (measured: 1200 ms vs 96 ms of OCR on the
// Mini-corridor plan). libgomp reads OMP_THREAD_LIMIT when it is loaded, before main(), so setting it
// later has no effect: when it is unset, set it and re-execute this same command line once.
// Returns only when no restart happened (the variable was set, or exec failed).
inline void RestartWithSingleThreadOcr() {
  if (std::getenv("OMP_THREAD_LIMIT") != nullptr) return;
  setenv("OMP_THREAD_LIMIT", "1", 0);
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  for (size_t i = 0; i < all.size();) {
    const size_t end = all.find('\0', i);
    args.push_back(all.substr(i, end == std::string::npos ? std::string::npos : end - i));
    if (end == std::string::npos) break;
    i = end + 1;
  }
  if (args.empty()) return;
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv("/proc/self/exe", argv.data());  // returns only on failure: carry on, slower
}

}  // namespace wfcli
